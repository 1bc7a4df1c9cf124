// SPDX-License-Identifier: Apache-2.0
#pragma once
// A small command-line option parser: long options only (--name VALUE, --name=VALUE,
// --flag), a generated --help, and errors that name the option. The commands are few
// and their options simple, so this is kept in-house rather than pulling in a library.

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "staracc/core/result.hpp"

namespace staracc::service {

class OptionParser {
 public:
  OptionParser(std::string usage, std::string summary);

  void flag(std::string name, std::string help, bool* out);
  void value(std::string name, std::string metavar, std::string help, std::string* out);
  void values(std::string name, std::string metavar, std::string help,
              std::vector<std::string>* out);
  // --mission FILE|NAME, as every command that reads a mission dictionary takes it, with its
  // default said once; `what` is what the dictionary describes in this command.
  void mission(std::string* out, const std::string& what = "the mission dictionary");
  // Arguments that are not options, e.g. FILE...; without this, any is an error.
  void positionals(std::string metavar, std::string help, std::vector<std::string>* out);

  // Parses; false when --help was asked (the help is then in help()).
  Result<bool> parse(std::span<char* const> args);
  // Parses as a command does: bad usage is reported on stderr as "COMMAND: what" and
  // --help prints the help on stdout. Returns the exit code to end with then, or
  // nothing when the command should go on.
  std::optional<int> parse_command_line(std::span<char* const> args, const std::string& command);
  std::string help() const;

 private:
  struct Option {
    std::string name, metavar, help;
    bool* flag = nullptr;
    std::string* value = nullptr;
    std::vector<std::string>* values = nullptr;
  };
  const Option* find(const std::string& name) const;

  std::string usage_, summary_;
  std::vector<Option> options_;
  bool version_asked_ = false;  // --version was given: print it instead of the help
  std::string positional_metavar_, positional_help_;
  std::vector<std::string>* positionals_ = nullptr;
};

// A number of seconds, 0 or more, given to `flag` ("--settle 300").
Result<double> parse_seconds(const std::string& text, const std::string& flag);
// A whole number from `min` to `max` given to `flag` ("--workers 2").
Result<std::size_t> parse_count(const std::string& text, const std::string& flag, std::size_t min,
                                std::size_t max);

}  // namespace staracc::service
