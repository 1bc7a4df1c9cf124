// SPDX-License-Identifier: Apache-2.0
// The orbits repository in SQL: orbits found in the dual-unit samples (METHODS §5),
// refreshed from the commit log of what the ingest stored since the last refresh.

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "repositories.hpp"
#include "sql_blocks.hpp"

namespace staracc::store {
namespace {

Result<std::vector<std::int64_t>> unit_ids(const sql::Database& db, std::int64_t mission) {
  return all_rows<std::int64_t>(db,
                                scoped("SELECT id FROM unit WHERE mission_id = {mission}", mission),
                                [](const sql::Statement& s) { return s.column_int(0); });
}

// Samples of every kind stored in [from, to): what a job of the orbit would read. Per
// unit, so that each count is a range of the (unit_id, block) primary key.
Result<std::int64_t> samples_in(const sql::Database& db, std::int64_t mission, double from,
                                double to) {
  std::int64_t n = 0;
  auto count = [&](const std::string& text, std::optional<std::int64_t> unit) -> Result<void> {
    auto s = sql::Statement::prepare(db, text);
    if (!s) return s.failure();
    s.value().bind(1, from);
    s.value().bind(2, to);
    if (unit) s.value().bind(3, *unit);
    auto c = s.value().first_row([](const sql::Statement& row) { return row.column_int(0); });
    if (!c) return c.failure();
    n += c.value().value_or(0);
    return {};
  };
  auto ids = unit_ids(db, mission);
  if (!ids) return ids.failure();
  for (std::int64_t id : ids.value()) {
    const auto attitude = count_interval<telemetry::AttitudeSample>(db, id, from, to);
    if (!attitude) return attitude.failure();
    const auto aux = count_interval<telemetry::AuxSample>(db, id, from, to);
    if (!aux) return aux.failure();
    n += static_cast<std::int64_t>(attitude.value().n + aux.value().n);
  }
  auto r = count(scoped("SELECT count(*) FROM dual_sample WHERE mission_id = {mission} AND "
                        "time >= ?1 AND time < ?2",
                        mission),
                 std::nullopt);
  if (!r) return r.failure();
  return n;
}

// One query's single integer, or nothing when its row or value is null.
Result<std::optional<std::int64_t>> scalar(const sql::Database& db, const std::string& text,
                                           std::initializer_list<double> params) {
  auto s = sql::Statement::prepare(db, text);
  if (!s) return s.failure();
  int i = 1;
  for (double p : params) s.value().bind(i++, p);
  auto v =
      s.value().first_row([](const sql::Statement& row) { return row.column_optional_int(0); });
  if (!v) return v.failure();
  return v.value().value_or(std::nullopt);
}

// The commit log entries since the last refresh: the newest's sequence number, and
// the span of sample times they stored. None when nothing was committed since.
struct CommittedSpan {
  std::int64_t newest;
  double lo, hi;
};

Result<std::optional<CommittedSpan>> unseen_span(const sql::Database& db, std::int64_t mission) {
  const auto seen =
      scalar(db, scoped("SELECT orbits_seq FROM mission WHERE id = {mission}", mission), {});
  if (!seen) return seen.failure();
  auto span = sql::Statement::prepare(
      db, scoped("SELECT max(seq), min(min_time), max(max_time) FROM commit_log "
                 "WHERE mission_id = {mission} AND seq > ?1",
                 mission));
  if (!span) return span.failure();
  span.value().bind(1, seen.value().value_or(0));
  auto got = span.value().first_row([](const sql::Statement& s) {
    return s.column_is_null(0) ? std::nullopt
                               : std::optional<CommittedSpan>(CommittedSpan{
                                     s.column_int(0), s.column_double(1), s.column_double(2)});
  });
  if (!got) return got.failure();
  return got.value().value_or(std::nullopt);
}

// The orbit numbers to look at again: those with dual samples in [lo, hi], those
// whose interval holds any of it, and the one before them (its end may move).
Result<std::set<std::int64_t>> orbits_touched(const sql::Database& db, std::int64_t mission,
                                              double lo, double hi) {
  std::set<std::int64_t> numbers;
  auto collect = [&](const std::string& text) -> Result<void> {
    auto s = sql::Statement::prepare(db, scoped(text, mission));
    if (!s) return s.failure();
    s.value().bind(1, lo);
    s.value().bind(2, hi);
    return s.value().each_row(
        [&](const sql::Statement& row) { numbers.insert(row.column_int(0)); });
  };
  if (auto r = collect("SELECT DISTINCT orbit FROM dual_sample WHERE mission_id = {mission} AND "
                       "time >= ?1 AND time <= ?2");
      !r)
    return r.failure();
  if (auto r = collect("SELECT number FROM orbit WHERE mission_id = {mission} AND start <= ?2 AND "
                       "(\"end\" IS NULL OR \"end\" > ?1)");
      !r)
    return r.failure();
  if (!numbers.empty()) {
    auto prev = scalar(db,
                       scoped("SELECT max(orbit) FROM dual_sample WHERE mission_id = {mission} AND "
                              "orbit < ?1",
                              mission),
                       {static_cast<double>(*numbers.begin())});
    if (!prev) return prev.failure();
    if (prev.value()) numbers.insert(*prev.value());
  }
  return numbers;
}

// changed_at moves only when what a job would read moves: its data or its bounds.
constexpr const char* kUpsertOrbit =
    "INSERT INTO orbit (mission_id, number, start, \"end\", first_arg_lat_deg, partial, complete, "
    "data_mark, changed_at) "
    "VALUES ({mission}, ?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8) "
    "ON CONFLICT (mission_id, number) DO UPDATE SET "
    "changed_at = CASE WHEN orbit.data_mark != excluded.data_mark "
    "OR orbit.\"end\" IS DISTINCT FROM excluded.\"end\" OR orbit.start != excluded.start "
    "THEN excluded.changed_at ELSE orbit.changed_at END, "
    "start = excluded.start, \"end\" = excluded.\"end\", "
    "first_arg_lat_deg = excluded.first_arg_lat_deg, "
    "partial = excluded.partial, complete = excluded.complete, data_mark = excluded.data_mark "
    "WHERE orbit.data_mark != excluded.data_mark OR orbit.\"end\" IS DISTINCT FROM "
    "excluded.\"end\" "
    "OR orbit.start != excluded.start OR orbit.complete != excluded.complete";

// One orbit's row, new or again: the rows changed (0 or 1).
struct OrbitRow {
  std::int64_t number;
  double start;
  std::optional<double> end;
  double first_arg_lat_deg;
  bool partial;
  std::int64_t data_mark;
};

Result<std::size_t> upsert_orbit(sql::Database& db, sql::Statement& u, const OrbitRow& o,
                                 double now_unix) {
  u.bind(1, o.number);
  u.bind(2, o.start);
  u.bind(3, o.end);
  u.bind(4, o.first_arg_lat_deg);
  u.bind(5, std::int64_t{o.partial ? 1 : 0});
  u.bind(6, std::int64_t{o.end ? 1 : 0});
  u.bind(7, o.data_mark);
  u.bind(8, now_unix);
  if (auto x = u.run(); !x) return x.failure();
  return static_cast<std::size_t>(db.changes());
}

// Writes orbits from their dual samples (METHODS §5): orbit n starts at its first dual
// sample and ends where the next orbit received starts, or at most longest_orbit_s
// after its start; the last one is still open.
class OrbitWriter {
 public:
  static Result<OrbitWriter> prepare(sql::Database& db, std::int64_t mission) {
    OrbitWriter w(db, mission);
    auto first_of = sql::Statement::prepare(
        db, scoped("SELECT time, arg_lat_deg FROM dual_sample WHERE mission_id = {mission} AND "
                   "orbit = ?1 ORDER BY time LIMIT 1",
                   mission));
    auto next_of = sql::Statement::prepare(
        db, scoped("SELECT orbit FROM dual_sample WHERE mission_id = {mission} AND orbit > ?1 "
                   "ORDER BY orbit LIMIT 1",
                   mission));
    auto upsert = sql::Statement::prepare(db, scoped(kUpsertOrbit, mission));
    for (auto* st : {&first_of, &next_of, &upsert}) {
      if (!*st) return st->failure();
    }
    w.first_of_.emplace(std::move(first_of.value()));
    w.next_of_.emplace(std::move(next_of.value()));
    w.upsert_.emplace(std::move(upsert.value()));
    return w;
  }

  // Orbit n again: the rows changed (0 or 1).
  Result<std::size_t> write(std::int64_t n, const OrbitRules& rules, double now_unix) {
    const auto start = first(n);
    if (!start) return start.failure();
    if (!start.value()) return std::size_t{0};  // no dual sample of this number
    next_of_->bind(1, n);
    const auto next = next_of_->first_row([](const sql::Statement& s) { return s.column_int(0); });
    if (!next) return next.failure();
    std::optional<double> end;
    if (next.value()) {
      const auto next_start = first(*next.value());
      if (!next_start) return next_start.failure();
      if (next_start.value()) end = next_start.value()->first;
    }
    const auto [start_time, first_arg_lat_deg] = *start.value();
    if (end) end = std::min(*end, start_time + rules.longest_orbit_s);
    auto mark = samples_in(db_, mission_, start_time,
                           end.value_or(std::numeric_limits<double>::infinity()));
    if (!mark) return mark.failure();
    return upsert_orbit(db_, *upsert_,
                        {n, start_time, end, first_arg_lat_deg,
                         first_arg_lat_deg > rules.partial_above_deg, mark.value()},
                        now_unix);
  }

 private:
  OrbitWriter(sql::Database& db, std::int64_t mission) : db_(db), mission_(mission) {}

  // The first dual sample of orbit n: its time and argument of latitude.
  Result<std::optional<std::pair<double, double>>> first(std::int64_t n) {
    first_of_->bind(1, n);
    return first_of_->first_row([](const sql::Statement& s) {
      return std::make_pair(s.column_double(0), s.column_double(1));
    });
  }

  sql::Database& db_;
  std::int64_t mission_;
  std::optional<sql::Statement> first_of_, next_of_, upsert_;
};

}  // namespace

SqlOrbits::SqlOrbits(sql::Database& db, std::int64_t mission)
    : db_(db),
      mission_(mission),
      by_number_(scoped(std::string("SELECT ") + kOrbitColumns +
                            " FROM orbit WHERE mission_id = {mission} AND number = ?1",
                        mission)) {}

OrbitRecord orbit_of(const sql::Statement& s) {
  OrbitRecord o;
  o.number = static_cast<std::uint32_t>(s.column_int(0));
  o.start = s.column_double(1);
  o.end = s.column_optional_double(2);
  o.first_arg_lat_deg = s.column_double(3);
  o.partial = s.column_int(4) != 0;
  o.complete = s.column_int(5) != 0;
  o.data_mark = s.column_int(6);
  o.changed_at = s.column_double(7);
  return o;
}

namespace {

// The earliest attitude sample of any unit in [from, to).
Result<std::optional<double>> first_attitude_time(const sql::Database& db, std::int64_t mission,
                                                  double from, double to) {
  auto ids = unit_ids(db, mission);
  if (!ids) return ids.failure();
  std::optional<double> first;
  for (std::int64_t id : ids.value()) {
    const auto t = first_time<telemetry::AttitudeSample>(db, id, from, to);
    if (!t) return t.failure();
    if (t.value() && (!first || *t.value() < *first)) first = t.value();
  }
  return first;
}

// Orbits by the clock (METHODS §5, without dual-unit samples): orbit n is
// [node + (n - 1) P, node + n P); it is complete once a sample after its end is
// stored, partial when its first sample is past partial_above_deg of the orbit.
Result<std::size_t> write_clock_orbits(sql::Database& db, std::int64_t mission,
                                       const OrbitRules& rules, const CommittedSpan& span,
                                       double now_unix) {
  const OrbitClock& c = *rules.clock;
  auto number_at = [&](double t) {
    return static_cast<std::int64_t>(std::floor((t - c.node_unix) / c.period_s)) + 1;
  };
  // Samples before orbit 1's node belong to no orbit; the orbit before the span may
  // have become complete.
  const std::int64_t lo = std::max<std::int64_t>(1, number_at(span.lo) - 1);
  const std::int64_t hi = number_at(span.hi);
  auto upsert = sql::Statement::prepare(db, scoped(kUpsertOrbit, mission));
  if (!upsert) return upsert.failure();
  std::size_t changed = 0;
  for (std::int64_t n = lo; n <= hi; ++n) {
    const double start = c.node_unix + static_cast<double>(n - 1) * c.period_s;
    const double end = start + c.period_s;
    const auto first = first_attitude_time(db, mission, start, end);
    if (!first) return first.failure();
    if (!first.value()) continue;  // nothing in this orbit
    const auto later =
        first_attitude_time(db, mission, end, std::numeric_limits<double>::infinity());
    if (!later) return later.failure();
    auto mark = samples_in(db, mission, start, end);
    if (!mark) return mark.failure();
    const double arg_lat = (*first.value() - start) / c.period_s * 360.0;
    auto r = upsert_orbit(db, upsert.value(),
                          {n, start, later.value() ? std::optional<double>(end) : std::nullopt,
                           arg_lat, arg_lat > rules.partial_above_deg, mark.value()},
                          now_unix);
    if (!r) return r.failure();
    changed += r.value();
  }
  return changed;
}

// Orbits from the dual-unit samples' orbit numbers (METHODS §5).
Result<std::size_t> write_dual_orbits(sql::Database& db, std::int64_t mission,
                                      const OrbitRules& rules, const CommittedSpan& span,
                                      double now_unix) {
  const auto numbers = orbits_touched(db, mission, span.lo, span.hi);
  if (!numbers) return numbers.failure();
  auto writer = OrbitWriter::prepare(db, mission);
  if (!writer) return writer.failure();
  std::size_t changed = 0;
  for (std::int64_t n : numbers.value()) {
    const auto c = writer.value().write(n, rules, now_unix);
    if (!c) return c.failure();
    changed += c.value();
  }
  return changed;
}

}  // namespace

Result<std::size_t> SqlOrbits::refresh(const OrbitRules& rules, double now_unix) {
  sql::Database& db = db_;
  if (now_unix == 0) now_unix = unix_now();
  // The reads and the writes in one IMMEDIATE transaction: a read snapshot that turns
  // into a write after the store writer has committed fails at once ("database is
  // locked", SQLITE_BUSY_SNAPSHOT) instead of waiting its turn.
  sql::Transaction tx(db);
  if (auto r = tx.begin(sql::Transaction::kImmediate); !r) return r.failure();
  // Only the orbits that the batches committed since the last refresh touched: every
  // committed batch logs the span of sample times it stored (commit_log).
  const auto span = unseen_span(db, mission_);
  if (!span) return span.failure();
  if (!span.value()) return std::size_t{0};  // nothing new
  const auto changed = rules.clock
                           ? write_clock_orbits(db, mission_, rules, *span.value(), now_unix)
                           : write_dual_orbits(db, mission_, rules, *span.value(), now_unix);
  if (!changed) return changed.failure();
  auto mark_seen = sql::Statement::prepare(
      db, scoped("UPDATE mission SET orbits_seq = ?1 WHERE id = {mission}", mission_));
  if (!mark_seen) return mark_seen.failure();
  mark_seen.value().bind(1, span.value()->newest);
  if (auto x = mark_seen.value().run(); !x) return x.failure();
  if (auto x = tx.commit(); !x) return x.failure();
  return changed.value();
}

Result<std::vector<OrbitRecord>> SqlOrbits::all() const {
  return all_rows<OrbitRecord>(
      db_,
      scoped(std::string("SELECT ") + kOrbitColumns +
                 " FROM orbit WHERE mission_id = {mission} ORDER BY number",
             mission_),
      orbit_of);
}

Result<std::optional<OrbitRecord>> SqlOrbits::find(std::uint32_t number) const {
  auto s = by_number_.get(db_);
  if (!s) return s.failure();
  s.value()->bind(1, std::int64_t{number});
  return s.value()->first_row(orbit_of);
}

Result<std::vector<OrbitRecord>> SqlOrbits::page(std::optional<double> from,
                                                 std::optional<double> to,
                                                 std::optional<std::uint32_t> after,
                                                 std::size_t limit, bool newest_first) const {
  const char* order = newest_first ? " AND number < ?3 ORDER BY number DESC LIMIT ?4"
                                   : " AND number > ?3 ORDER BY number LIMIT ?4";
  const std::int64_t no_cursor = newest_first ? std::numeric_limits<std::int64_t>::max() : -1;
  return all_rows<OrbitRecord>(db_,
                               scoped(std::string("SELECT ") + kOrbitColumns +
                                          " FROM orbit WHERE mission_id = {mission} AND "
                                          "start >= ?1 AND start < ?2" +
                                          order,
                                      mission_),
                               orbit_of, [&](sql::Statement& s) {
                                 s.bind(1, from.value_or(-std::numeric_limits<double>::infinity()));
                                 s.bind(2, to.value_or(std::numeric_limits<double>::infinity()));
                                 s.bind(3, after ? std::int64_t{*after} : no_cursor);
                                 s.bind(4, static_cast<std::int64_t>(limit));
                               });
}

}  // namespace staracc::store
