// SPDX-License-Identifier: Apache-2.0
#include "sql_blocks.hpp"

#include <algorithm>
#include <cmath>

namespace staracc::store {

using telemetry::AttitudeSample;
using telemetry::AuxSample;

template <>
const char* block_table<AttitudeSample>() {
  return "attitude_block";
}
template <>
const char* block_table<AuxSample>() {
  return "aux_block";
}

namespace {

// Writes a block's row: its samples must be sorted, unique in time, and not empty.
template <class Sample>
Result<void> put_block(sql::Statement& put, std::int64_t unit_id, std::int64_t block,
                       const blocks::Block<Sample>& b) {
  const std::vector<std::uint8_t> bytes = blocks::encode(b);
  put.bind(1, unit_id);
  put.bind(2, block);
  put.bind(3, b.samples.front().time);
  put.bind(4, b.samples.back().time);
  put.bind(5, static_cast<std::int64_t>(b.samples.size()));
  put.bind(6, std::span<const std::uint8_t>(bytes));
  return put.run();
}

template <class Sample>
Result<sql::Statement> prepare_put(sql::Database& db) {
  const std::string table = block_table<Sample>();
  return sql::Statement::prepare(
      db, "INSERT INTO " + table +
              " (unit_id, block, first_time, last_time, n, data) VALUES (?1, ?2, ?3, ?4, ?5, ?6) "
              "ON CONFLICT (unit_id, block) DO UPDATE SET first_time = excluded.first_time, "
              "last_time = excluded.last_time, n = excluded.n, data = excluded.data");
}

}  // namespace

void bind_block_range(sql::Statement& s, std::int64_t unit_id, double from, double to) {
  s.bind(1, unit_id);
  s.bind(2, blocks::block_of(from));
  s.bind(3, blocks::block_of(to));
}

template <class Sample>
Result<BlockWriter<Sample>> BlockWriter<Sample>::prepare(sql::Database& db) {
  auto get = sql::Statement::prepare(db, std::string("SELECT data FROM ") + block_table<Sample>() +
                                             " WHERE unit_id = ?1 AND block = ?2");
  if (!get) return get.failure();
  auto put = prepare_put<Sample>(db);
  if (!put) return put.failure();
  return BlockWriter(std::move(get).value(), std::move(put).value());
}

template <class Sample>
Result<blocks::MergeCount> BlockWriter<Sample>::store(std::int64_t unit_id,
                                                      std::span<const Sample> samples,
                                                      std::int64_t source_id) {
  for (const Sample& s : samples) {
    if (!std::isfinite(s.time)) return make_error("a sample with a time that is not a number");
  }
  sorted_.assign(samples.begin(), samples.end());
  // Stable: of two samples at one time, the first received is the one stored.
  std::stable_sort(sorted_.begin(), sorted_.end(),
                   [](const Sample& a, const Sample& b) { return a.time < b.time; });
  blocks::MergeCount all;
  for (std::size_t first = 0; first < sorted_.size();) {
    const std::int64_t block = blocks::block_of(sorted_[first].time);
    std::size_t end = first;
    while (end < sorted_.size() && blocks::block_of(sorted_[end].time) == block) ++end;
    get_.bind(1, unit_id);
    get_.bind(2, block);
    block_.clear();
    Result<void> decoded;
    auto found = get_.first_row([&](const sql::Statement& row) {
      decoded = blocks::decode(row.column_blob(0), block_);
      return true;
    });
    if (!found) return found.failure();
    if (!decoded) return decoded.failure().in("block " + std::to_string(block) + ": ");
    const blocks::MergeCount c = blocks::merge<Sample>(
        block_, std::span<const Sample>(sorted_).subspan(first, end - first), source_id);
    if (c.stored > 0) {
      if (auto r = put_block(put_, unit_id, block, block_); !r) return r.failure();
      all.min_time = all.stored == 0 ? c.min_time : std::min(all.min_time, c.min_time);
      all.max_time = all.stored == 0 ? c.max_time : std::max(all.max_time, c.max_time);
    }
    all.stored += c.stored;
    all.duplicates += c.duplicates;
    first = end;
  }
  return all;
}

template <class Sample>
std::string blocks_query() {
  return std::string("SELECT data FROM ") + block_table<Sample>() +
         " WHERE unit_id = ?1 AND block >= ?2 AND block <= ?3 ORDER BY block";
}

template <class Sample>
std::string blocks_size_query() {
  return std::string("SELECT coalesce(sum(n), 0) FROM ") + block_table<Sample>() +
         " WHERE unit_id = ?1 AND block >= ?2 AND block <= ?3";
}

template <class Sample>
Result<void> append_interval(CachedStatement& query, CachedStatement& size_query,
                             const sql::Database& db, std::int64_t unit_id, double from, double to,
                             std::vector<Sample>& out) {
  auto size = size_query.get(db);
  if (!size) return size.failure();
  bind_block_range(*size.value(), unit_id, from, to);
  auto n = size.value()->first_row([](const sql::Statement& row) { return row.column_int(0); });
  if (!n) return n.failure();
  out.reserve(out.size() +
              static_cast<std::size_t>(std::max<std::int64_t>(0, n.value().value_or(0))));
  auto s = query.get(db);
  if (!s) return s.failure();
  bind_block_range(*s.value(), unit_id, from, to);
  Result<void> decoded;
  auto r = s.value()->each_row([&](const sql::Statement& row) {
    if (decoded) decoded = blocks::append(row.column_blob(0), from, to, out);
  });
  if (!r) return r;
  return decoded;
}

namespace {

// Counts the samples in [from, to) of a unit's blocks, block by block in time order,
// until `more(count so far)` says enough.
template <class Sample, class More>
Result<blocks::TimeSpanCount> count_blocks(const sql::Database& db, std::int64_t unit_id,
                                           double from, double to, More more) {
  auto s = sql::Statement::prepare(db, blocks_query<Sample>());
  if (!s) return s.failure();
  bind_block_range(s.value(), unit_id, from, to);
  blocks::TimeSpanCount all;
  while (more(all)) {
    auto row = s.value().step();
    if (!row) return row.failure();
    if (!row.value()) break;
    const auto c = blocks::count_times(s.value().column_blob(0), from, to);
    if (!c) return c.failure();
    if (all.n == 0) all.first = c.value().first;  // blocks come in time order
    all.n += c.value().n;
  }
  return all;
}

}  // namespace

template <class Sample>
Result<blocks::TimeSpanCount> count_interval(const sql::Database& db, std::int64_t unit_id,
                                             double from, double to) {
  return count_blocks<Sample>(db, unit_id, from, to,
                              [](const blocks::TimeSpanCount&) { return true; });
}

template <class Sample>
Result<std::optional<double>> first_time(const sql::Database& db, std::int64_t unit_id, double from,
                                         double to) {
  const auto c = count_blocks<Sample>(
      db, unit_id, from, to, [](const blocks::TimeSpanCount& so_far) { return so_far.n == 0; });
  if (!c) return c.failure();
  if (c.value().n == 0) return std::optional<double>{};
  return std::optional<double>{c.value().first};
}

namespace {

AttitudeSample attitude_row(const sql::Statement& s) {
  AttitudeSample a;
  a.time = s.column_double(1);
  a.q = {s.column_double(2), s.column_double(3), s.column_double(4), s.column_double(5)};
  a.valid = s.column_int(6) == 1;
  a.mode = static_cast<std::uint8_t>(s.column_int(7));
  return a;
}

AuxSample aux_row(const sql::Statement& s) {
  AuxSample a;
  a.time = s.column_double(1);
  a.gray_dn = s.column_optional_double(2);
  if (!s.column_is_null(3)) {
    a.stars =
        telemetry::StarCounts{static_cast<int>(s.column_int(3)), static_cast<int>(s.column_int(4)),
                              static_cast<int>(s.column_int(5))};
  }
  a.mount_temp_c = s.column_optional_double(6);
  a.detector_temp_c = s.column_optional_double(7);
  a.integration_ms = s.column_optional_double(8);
  return a;
}

// Streams a row table in key order into blocks, one block in memory at a time.
template <class Sample, class Of>
Result<void> pack_table(sql::Database& db, const std::string& select, int source_column, Of of) {
  auto rows = sql::Statement::prepare(db, select);
  if (!rows) return rows.failure();
  auto put = prepare_put<Sample>(db);
  if (!put) return put.failure();
  blocks::Block<Sample> b;
  std::int64_t unit = 0, block = 0;
  Result<void> written;
  auto flush = [&] {
    if (written && !b.samples.empty()) written = put_block(put.value(), unit, block, b);
    b.clear();
  };
  auto r = rows.value().each_row([&](const sql::Statement& row) {
    const std::int64_t u = row.column_int(0);
    const Sample s = of(row);
    const std::int64_t k = blocks::block_of(s.time);
    if (u != unit || k != block) {
      flush();
      unit = u;
      block = k;
    }
    b.samples.push_back(s);
    b.sources.push_back(row.column_optional_int(source_column).value_or(0));
  });
  flush();
  if (!r) return r;
  return written;
}

}  // namespace

Result<void> pack_sample_rows(sql::Database& db) {
  // A store whose version was set back by hand has its blocks already.
  auto rows = all_rows<std::int64_t>(
      db, "SELECT count(*) FROM sqlite_schema WHERE name IN ('attitude_sample', 'aux_sample')",
      [](const sql::Statement& s) { return s.column_int(0); });
  if (!rows) return rows.failure();
  if (rows.value().empty() || rows.value().front() == 0) return {};
  if (auto r = pack_table<AttitudeSample>(
          db,
          "SELECT unit_id, time, q0, q1, q2, q3, valid, mode, source_id FROM attitude_sample "
          "ORDER BY unit_id, time",
          8, attitude_row);
      !r) {
    return r.failure().in("packing attitude_sample: ");
  }
  if (auto r = pack_table<AuxSample>(
          db,
          "SELECT unit_id, time, gray_dn, detected, guide, attitude_stars, mount_temp_c, "
          "detector_temp_c, integration_ms, source_id FROM aux_sample ORDER BY unit_id, time",
          9, aux_row);
      !r) {
    return r.failure().in("packing aux_sample: ");
  }
  return db.exec("DROP TABLE attitude_sample; DROP TABLE aux_sample;");
}

template class BlockWriter<AttitudeSample>;
template class BlockWriter<AuxSample>;
template std::string blocks_query<AttitudeSample>();
template std::string blocks_query<AuxSample>();
template std::string blocks_size_query<AttitudeSample>();
template std::string blocks_size_query<AuxSample>();
template Result<void> append_interval(CachedStatement&, CachedStatement&, const sql::Database&,
                                      std::int64_t, double, double, std::vector<AttitudeSample>&);
template Result<void> append_interval(CachedStatement&, CachedStatement&, const sql::Database&,
                                      std::int64_t, double, double, std::vector<AuxSample>&);
template Result<blocks::TimeSpanCount> count_interval<AttitudeSample>(const sql::Database&,
                                                                      std::int64_t, double, double);
template Result<std::optional<double>> first_time<AttitudeSample>(const sql::Database&,
                                                                  std::int64_t, double, double);
template Result<blocks::TimeSpanCount> count_interval<AuxSample>(const sql::Database&, std::int64_t,
                                                                 double, double);

}  // namespace staracc::store
