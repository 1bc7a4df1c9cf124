// SPDX-License-Identifier: Apache-2.0
// staracc check-store: whether a store's file is sound, before an operator trusts it
// or after a fault (a full disk, a crash of the machine, a copy that was cut short).
// serve and ingest run the quick check at their start; this command runs it, or the
// full one, on request (docs/store.md, "Corruption").

#include <cstdio>
#include <string>

#include "commands.hpp"
#include "options.hpp"
#include "staracc/store/store.hpp"

namespace staracc::service {

int check_store_command(std::span<char* const> args) {
  std::string db;
  bool full = false;
  OptionParser p("staracc check-store --db PATH [--full]",
                 "Checks that a store is sound: SQLite's quick check (its pages and tables, in "
                 "about\nthe time of reading the file once), or with --full its integrity check "
                 "(every index\nagainst its table as well). Exits 0 when sound, 1 with the "
                 "damage found and what to\ndo. A PostgreSQL store checks its own pages (data "
                 "checksums): it is only opened.");
  p.value("db", "PATH|URI", "the store: an SQLite file or a postgresql:// URI", &db);
  p.flag("full", "the full integrity check (slower)", &full);
  if (const auto done = p.parse_command_line(args, "staracc check-store")) return *done;
  if (db.empty()) {
    std::fprintf(stderr, "staracc check-store: give --db PATH (see --help)\n");
    return kExitUsage;
  }
  // An existing store only: checking never makes one, nor migrates it.
  const Result<void> sound = store::Store::check_location(db, full);
  if (!sound) {
    std::fprintf(stderr, "staracc check-store: %s\n", sound.error().c_str());
    return kExitFailure;
  }
  std::printf("%s: sound (%s check)\n", store::redacted_location(db).c_str(),
              full ? "full integrity" : "quick");
  return kExitOk;
}

}  // namespace staracc::service
