// SPDX-License-Identifier: Apache-2.0
#include "options.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <optional>

#include "commands.hpp"

namespace staracc::service {

OptionParser::OptionParser(std::string usage, std::string summary)
    : usage_(std::move(usage)), summary_(std::move(summary)) {}

void OptionParser::flag(std::string name, std::string help, bool* out) {
  options_.push_back({std::move(name), "", std::move(help), out, nullptr, nullptr});
}

void OptionParser::value(std::string name, std::string metavar, std::string help,
                         std::string* out) {
  options_.push_back({std::move(name), std::move(metavar), std::move(help), nullptr, out, nullptr});
}

void OptionParser::values(std::string name, std::string metavar, std::string help,
                          std::vector<std::string>* out) {
  options_.push_back({std::move(name), std::move(metavar), std::move(help), nullptr, nullptr, out});
}

void OptionParser::mission(std::string* out, const std::string& what) {
  value("mission", "FILE|NAME",
        what + ": a file, or an installed dictionary's name such as cygnss-nst" +
            " (default $STARACC_MISSION, else the built-in PuJiang-1)",
        out);
}

void OptionParser::positionals(std::string metavar, std::string help,
                               std::vector<std::string>* out) {
  positional_metavar_ = std::move(metavar);
  positional_help_ = std::move(help);
  positionals_ = out;
}

const OptionParser::Option* OptionParser::find(const std::string& name) const {
  auto it = std::find_if(options_.begin(), options_.end(),
                         [&](const Option& o) { return o.name == name; });
  return it == options_.end() ? nullptr : &*it;
}

Result<bool> OptionParser::parse(std::span<char* const> args) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    std::string arg = args[i];
    if (arg == "--help" || arg == "-h") return false;
    if (arg == "--version") {
      version_asked_ = true;
      return false;
    }
    if (arg.rfind("--", 0) != 0 || arg == "--") {
      if (positionals_ == nullptr) {
        return make_error("unexpected argument '" + arg + "' (see --help)");
      }
      positionals_->push_back(arg);
      continue;
    }
    std::string name = arg.substr(2);
    std::optional<std::string> inline_value;
    if (const auto eq = name.find('='); eq != std::string::npos) {
      inline_value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    const Option* o = find(name);
    if (o == nullptr) return make_error("unknown option --" + name + " (see --help)");
    if (o->flag != nullptr) {
      if (inline_value) return make_error("option --" + name + " takes no value");
      *o->flag = true;
      continue;
    }
    std::string v;
    if (inline_value) {
      v = *inline_value;
    } else if (i + 1 < args.size()) {
      v = args[++i];
    } else {
      return make_error("option --" + name + " needs a value " + o->metavar);
    }
    if (o->value != nullptr) *o->value = v;
    if (o->values != nullptr) o->values->push_back(v);
  }
  return true;
}

std::optional<int> OptionParser::parse_command_line(std::span<char* const> args,
                                                    const std::string& command) {
  const auto parsed = parse(args);
  if (!parsed) {
    std::fprintf(stderr, "%s: %s\n", command.c_str(), parsed.error().c_str());
    return kExitUsage;
  }
  if (!parsed.value()) {
    if (version_asked_) {
      std::printf("staracc %s\n", kVersion);
    } else {
      std::fputs(help().c_str(), stdout);
    }
    return kExitOk;
  }
  return std::nullopt;
}

Result<double> parse_seconds(const std::string& text, const std::string& flag) {
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc{} || end != text.data() + text.size() || !(v >= 0) ||
      !std::isfinite(v)) {
    return make_error(flag + " " + text + ": give seconds, 0 or more");
  }
  return v;
}

Result<std::size_t> parse_count(const std::string& text, const std::string& flag, std::size_t min,
                                std::size_t max) {
  std::size_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc{} || end != text.data() + text.size() || v < min || v > max) {
    return make_error(flag + " " + text + ": give a whole number from " + std::to_string(min) +
                      " to " + std::to_string(max));
  }
  return v;
}

std::string OptionParser::help() const {
  std::string h = "usage: " + usage_ + "\n\n" + summary_ + "\n\noptions:\n";
  auto row = [&](const std::string& left, const std::string& text) {
    std::string l = "  " + left;
    if (l.size() < 26) {
      l.resize(26, ' ');
    } else {
      l += "\n" + std::string(26, ' ');
    }
    h += l + text + "\n";
  };
  if (positionals_ != nullptr) row(positional_metavar_, positional_help_);
  for (const Option& o : options_) {
    row("--" + o.name + (o.metavar.empty() ? "" : " " + o.metavar), o.help);
  }
  row("--help", "show this help");
  row("--version", "print the version");
  return h;
}

}  // namespace staracc::service
