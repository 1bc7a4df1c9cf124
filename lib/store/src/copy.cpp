// SPDX-License-Identifier: Apache-2.0
#include "staracc/store/copy.hpp"

#include <array>
#include <charconv>
#include <limits>

#include "migrations.hpp"
#include "sql.hpp"
#include "staracc/store/store.hpp"

namespace staracc::store {
namespace {

// Every table of the schema, each after those its foreign keys name.
constexpr std::array<const char*, 18> kTables = {"mission",
                                                 "unit",
                                                 "ingest_source",
                                                 "attitude_block",
                                                 "aux_block",
                                                 "orbit_angle_sample",
                                                 "dual_sample",
                                                 "orbit",
                                                 "orbit_counter_event",
                                                 "job",
                                                 "commit_log",
                                                 "meta",
                                                 "alert",
                                                 "alert_event",
                                                 "alert_track",
                                                 "alert_outbox",
                                                 "raw_checkpoint",
                                                 "link_window"};

// The identity columns, whose sequences must start above the ids copied.
constexpr std::array<std::pair<const char*, const char*>, 8> kIdentities = {
    {{"mission", "id"},
     {"orbit", "id"},
     {"unit", "id"},
     {"ingest_source", "id"},
     {"alert", "id"},
     {"alert_event", "id"},
     {"alert_outbox", "id"},
     {"commit_log", "seq"}}};

constexpr std::size_t kPieceBytes = 8 << 20;  // COPY in pieces of about 8 MB

Result<std::int64_t> rows_of(const sql::Database& db, const std::string& table) {
  auto s = sql::Statement::prepare(db, "SELECT count(*) FROM " + table);
  if (!s) return s.failure();
  auto n = s.value().first_row([](const sql::Statement& r) { return r.column_int(0); });
  if (!n) return n.failure();
  return n.value().value_or(0);
}

// One value in COPY's text format.
void append_value(std::string& out, const sql::Statement& row, int i) {
  switch (row.column_kind(i)) {
    case sql::ValueKind::kNull:
      out += "\\N";
      return;
    case sql::ValueKind::kInteger:
      out += std::to_string(row.column_int(i));
      return;
    case sql::ValueKind::kReal:
      out += sql::double_text(row.column_double(i));
      return;
    case sql::ValueKind::kText:
      for (const char c : row.column_text(i)) {
        if (c == '\\') {
          out += "\\\\";
        } else if (c == '\t') {
          out += "\\t";
        } else if (c == '\n') {
          out += "\\n";
        } else if (c == '\r') {
          out += "\\r";
        } else {
          out += c;
        }
      }
      return;
    case sql::ValueKind::kBlob: {
      static constexpr char kHex[] = "0123456789abcdef";
      out += "\\\\x";  // bytea's hex input, its backslash escaped for COPY
      for (const std::uint8_t b : row.column_blob(i)) {
        out += kHex[b >> 4];
        out += kHex[b & 15];
      }
      return;
    }
  }
}

// A table's rows from `src` into `dst` through COPY: how many were sent.
Result<std::int64_t> copy_table(const sql::Database& src, sql::Database& dst,
                                const std::string& table) {
  auto s = sql::Statement::prepare(src, "SELECT * FROM " + table);
  if (!s) return s.failure();
  std::string copy, rows;
  std::int64_t sent = 0;
  Result<void> written;
  auto each = s.value().each_row([&](const sql::Statement& row) {
    if (!written) return;
    if (copy.empty()) {
      copy = "COPY " + table + " (";
      for (int i = 0; i < row.column_count(); ++i)
        copy += (i > 0 ? ", \"" : "\"") + row.column_name(i) + "\"";
      copy += ") FROM STDIN";
    }
    for (int i = 0; i < row.column_count(); ++i) {
      if (i > 0) rows += '\t';
      append_value(rows, row, i);
    }
    rows += '\n';
    ++sent;
    if (rows.size() >= kPieceBytes) {
      written = dst.copy_in(copy, rows);
      rows.clear();
    }
  });
  if (!each) return each.failure();
  if (!written) return written.failure();
  if (!rows.empty()) {
    if (auto r = dst.copy_in(copy, rows); !r) return r.failure();
  }
  return sent;
}

}  // namespace

Result<std::vector<TableCopy>> copy_store(const std::string& from, const std::string& to,
                                          const std::function<void(const TableCopy&)>& progress) {
  if (!is_postgres_location(to))
    return make_error(to + ": the copy goes into PostgreSQL (a postgresql:// URI)");
  // Both at this staracc's schema, so that their tables are the same.
  int version = 0;
  auto src = open_upgraded(from, /*create=*/false, version);  // the copy's source must exist
  if (!src) return src.failure();
  auto dst = open_upgraded(to, /*create=*/true, version);
  if (!dst) return dst.failure();
  for (const char* table : kTables) {
    // A new store has its one unnamed mission, which the copy replaces.
    if (std::string_view(table) == "mission") continue;
    auto n = rows_of(dst.value(), table);
    if (!n) return n.failure();
    if (n.value() > 0) {
      return make_error(to + " already holds " + std::to_string(n.value()) + " row(s) of " + table +
                        ": the copy goes into a store without any");
    }
  }
  // One snapshot of the source, one transaction of the target.
  sql::Transaction read(src.value());
  if (auto r = read.begin(); !r) return r.failure();
  sql::Transaction write(dst.value());
  if (auto r = write.begin(sql::Transaction::kImmediate); !r) return r.failure();
  if (auto r = dst.value().exec("DELETE FROM mission"); !r) return r.failure();
  std::vector<TableCopy> out;
  for (const char* table : kTables) {
    auto sent = copy_table(src.value(), dst.value(), table);
    if (!sent) return sent.failure().in(std::string(table) + ": ");
    out.push_back({table, sent.value(), 0});
    if (progress) progress(out.back());
  }
  for (const auto& [table, column] : kIdentities) {
    const std::string t = table, c = column;
    if (auto r =
            dst.value().exec("SELECT setval(pg_get_serial_sequence('" + t + "', '" + c +
                             "'), (SELECT coalesce(max(" + c + "), 0) + 1 FROM " + t + "), false)");
        !r)
      return r.failure();
  }
  if (auto r = write.commit(); !r) return r.failure();
  for (TableCopy& t : out) {
    auto source_rows = rows_of(src.value(), t.table);
    if (!source_rows) return source_rows.failure();
    auto target_rows = rows_of(dst.value(), t.table);
    if (!target_rows) return target_rows.failure();
    t.source_rows = source_rows.value();
    t.target_rows = target_rows.value();
  }
  return out;
}

}  // namespace staracc::store
