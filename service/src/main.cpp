// SPDX-License-Identifier: Apache-2.0
// staracc: in-flight star tracker accuracy, orbit by orbit. One executable with a
// subcommand per job; `staracc <command> --help` explains each.

#include <cstdio>
#include <cstring>
#include <span>
#include <string_view>
#include <utility>

#include "commands.hpp"
#include "staracc/core/allocator.hpp"
#include "staracc/core/text.hpp"

namespace {

constexpr const char* kHelp =
    "usage: staracc <command> [options]\n"
    "\n"
    "StarAcc measures how accurate a satellite's star trackers are in flight, with the\n"
    "three methods of the PuJiang-1 paper: noise equivalent angle by epoch differences,\n"
    "total error by a sliding polynomial window, and the inter-boresight angle.\n"
    "\n"
    "commands:\n"
    "  serve      the daemon: live links, per-orbit jobs, the JSON HTTP API\n"
    "  ingest     decode archive files of CADUs into the store (SQLite or PostgreSQL)\n"
    "  process    find the orbits in the store and run each orbit's accuracy job\n"
    "  worker     run the store's queued orbit jobs, one of any number of processes and hosts\n"
    "  migrate    copy an SQLite store into PostgreSQL, its counts verified\n"
    "  analyze    accuracy analysis of stored samples or of CSV files (ground tests)\n"
    "  simulate   write a simulated PuJiang-1 archive or CSV data set, with its truth\n"
    "  check-config  check a daemon config as serve would at its start, without starting\n"
    "  check-store   check that a store's file is sound (serve and ingest do at their start)\n"
    "\n"
    "Run 'staracc help <command>' (or 'staracc <command> --help') for a command's options.\n";

using Command = int (*)(std::span<char* const>);

// The command of that name, for `staracc NAME` and `staracc help NAME`; none if unknown.
Command command_named(std::string_view name) {
  using namespace staracc::service;
  static constexpr std::pair<std::string_view, Command> kCommands[] = {
      {"serve", serve_command},
      {"ingest", ingest_command},
      {"process", process_command},
      {"analyze", analyze_command},
      {"worker", worker_command},
      {"migrate", migrate_command},
      {"simulate", simulate_command},
      {"check-config", check_config_command},
      {"check-store", check_store_command},
  };
  for (const auto& [n, run] : kCommands) {
    if (n == name) return run;
  }
  return nullptr;
}

}  // namespace

static int run_command(int argc, char** argv) {
  using namespace staracc::service;
  if (argc < 2) {
    std::fputs(kHelp, stderr);
    return kExitUsage;
  }
  const std::string_view command = argv[1];
  const std::span<char* const> rest(argv + 2, static_cast<std::size_t>(argc - 2));
  if (command == "help" && argc > 2) {
    // staracc help COMMAND: that command's --help.
    char help_flag[] = "--help";
    char* help_args[] = {help_flag};
    if (const auto run = command_named(argv[2])) return run(std::span<char* const>(help_args, 1));
    std::fprintf(stderr, "staracc help: unknown command '%s'\n\n%s", argv[2], kHelp);
    return kExitUsage;
  }
  if (command == "--help" || command == "-h" || command == "help") {
    std::fputs(kHelp, stdout);
    return kExitOk;
  }
  if (command == "--version") {
    std::printf("staracc %s\n", kVersion);
    return kExitOk;
  }
  if (const auto run = command_named(command)) return run(rest);
  std::fprintf(stderr, "staracc: unknown command '%s'\n\n%s", argv[1], kHelp);
  return kExitUsage;
}

// No exception ends the process with an abort: what escapes a command is a message
// and exit code 1 (a command's own errors are handled where they arise).
int main(int argc, char** argv) {
  staracc::keep_freed_memory_for_reuse();
  try {
    return run_command(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "staracc: %s\n", staracc::escape_control(e.what()).c_str());
  } catch (...) {
    std::fprintf(stderr, "staracc: failed\n");
  }
  return staracc::service::kExitFailure;
}
