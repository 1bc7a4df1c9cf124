// SPDX-License-Identifier: Apache-2.0
// staracc migrate: an SQLite store copied into PostgreSQL, its counts verified.

#include <cstdio>
#include <filesystem>

#include "commands.hpp"
#include "options.hpp"
#include "staracc/store/copy.hpp"
#include "staracc/store/store.hpp"

namespace staracc::service {

int migrate_command(std::span<char* const> args) {
  std::string from, to;
  OptionParser p(
      "staracc migrate --from PATH --to postgresql://…",
      "Copies a store (an SQLite file) into PostgreSQL: every table, row for row, in one\n"
      "transaction of the target, which must be a database without a store's rows (a\n"
      "new one: createdb). Both are brought to this staracc's schema first. Then each\n"
      "table's rows are counted on both sides; the exit status is 0 only when every\n"
      "count matches. The source is only read: stop the daemon writing to it first.");
  p.value("from", "PATH", "the store to copy", &from);
  p.value("to", "URI", "the PostgreSQL database to copy it into", &to);
  if (const auto done = p.parse_command_line(args, "staracc migrate")) return *done;
  if (from.empty() || to.empty()) {
    std::fprintf(stderr, "staracc migrate: give --from PATH and --to URI (see --help)\n");
    return kExitUsage;
  }
  if (!store::is_postgres_location(to)) {
    std::fprintf(stderr, "staracc migrate: --to %s is not a postgresql:// URI\n", to.c_str());
    return kExitUsage;
  }
  if (!store::is_postgres_location(from) && !std::filesystem::exists(from)) {
    std::fprintf(stderr, "staracc migrate: %s: no such store\n", from.c_str());
    return kExitFailure;
  }
  const auto copied = store::copy_store(from, to, [](const store::TableCopy& t) {
    std::fprintf(stderr, "staracc migrate: %s: %lld row(s) copied\n", t.table.c_str(),
                 static_cast<long long>(t.source_rows));
  });
  if (!copied) {
    std::fprintf(stderr, "staracc migrate: %s (nothing was copied)\n", copied.error().c_str());
    return kExitFailure;
  }
  bool whole = true;
  std::printf("%-20s %12s %12s\n", "table", "source", "target");
  for (const store::TableCopy& t : copied.value()) {
    const bool same = t.source_rows == t.target_rows;
    whole = whole && same;
    std::printf("%-20s %12lld %12lld%s\n", t.table.c_str(), static_cast<long long>(t.source_rows),
                static_cast<long long>(t.target_rows), same ? "" : "  DIFFERENT");
  }
  std::printf(whole ? "every table's rows counted on both sides: the copy is whole\n"
                    : "the counts differ: the copy is not whole\n");
  return whole ? kExitOk : kExitFailure;
}

}  // namespace staracc::service
