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

// The orbit numbers to look at again after samples of [lo, hi] were stored: those of
// the dual samples from one longest orbit before it on (the orbit before may end
// differently), and those of the orbits whose interval holds any of it or that are
// still open.
Result<std::set<std::int64_t>> numbers_touched(const sql::Database& db, std::int64_t mission,
                                               double lo, double hi, double longest_s) {
  std::set<std::int64_t> numbers;
  auto collect = [&](const std::string& text) -> Result<void> {
    auto s = sql::Statement::prepare(db, scoped(text, mission));
    if (!s) return s.failure();
    s.value().bind(1, lo - longest_s);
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
  return numbers;
}

// The numbers of the open orbits whose nominal end has passed by `now_unix`: closed
// by the clock though no later orbit has arrived (the orbit_open index holds only the
// open ones, a handful).
Result<std::set<std::int64_t>> numbers_due(const sql::Database& db, std::int64_t mission,
                                           double period_s, double now_unix) {
  const auto due = all_rows<std::int64_t>(
      db,
      scoped("SELECT number FROM orbit WHERE mission_id = {mission} AND complete = 0 AND "
             "start <= ?1",
             mission),
      [](const sql::Statement& row) { return row.column_int(0); },
      [&](sql::Statement& st) { st.bind(1, now_unix - period_s); });
  if (!due) return due.failure();
  return std::set<std::int64_t>(due.value().begin(), due.value().end());
}

// One orbit as its samples say it is; `id` is its row's, none for an orbit first found.
struct OrbitRow {
  std::optional<OrbitId> id;
  std::int64_t number;
  double start;
  std::optional<double> end;
  double first_arg_lat_deg;
  bool partial;
  std::int64_t data_mark;
};

// changed_at moves only when what a job would read moves: its data or its bounds.
constexpr const char* kUpdateOrbit =
    "UPDATE orbit SET changed_at = CASE WHEN data_mark != ?7 OR \"end\" IS DISTINCT FROM ?3 OR "
    "start != ?2 THEN ?8 ELSE changed_at END, "
    "number = ?1, start = ?2, \"end\" = ?3, first_arg_lat_deg = ?4, partial = ?5, complete = ?6, "
    "data_mark = ?7 "
    "WHERE id = ?9 AND (data_mark != ?7 OR \"end\" IS DISTINCT FROM ?3 OR start != ?2 OR "
    "complete != ?6)";
constexpr const char* kInsertOrbit =
    "INSERT INTO orbit (mission_id, number, start, \"end\", first_arg_lat_deg, partial, complete, "
    "data_mark, changed_at) VALUES ({mission}, ?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8) RETURNING id";

void bind_orbit_row(sql::Statement& u, const OrbitRow& o, double now_unix) {
  u.bind(1, o.number);
  u.bind(2, o.start);
  u.bind(3, o.end);
  u.bind(4, o.first_arg_lat_deg);
  u.bind(5, std::int64_t{o.partial ? 1 : 0});
  u.bind(6, std::int64_t{o.end ? 1 : 0});
  u.bind(7, o.data_mark);
  u.bind(8, now_unix);
}

// Where the counter did not count on at a newly found orbit (orbits.hpp, CounterEvent):
// recorded once, against the orbit, once every orbit of the refresh is written. Orbits
// found by an earlier refresh (ids below `first_new`) came first; among those of this
// refresh, the earlier in time.
Result<void> note_counter_event(sql::Database& db, std::int64_t mission, const OrbitRecord& o,
                                OrbitId first_new, const OrbitRules& rules) {
  auto before = sql::Statement::prepare(
      db, scoped("SELECT number, start FROM orbit WHERE mission_id = {mission} AND start < ?1 "
                 "ORDER BY start DESC LIMIT 1",
                 mission));
  if (!before) return before.failure();
  before.value().bind(1, o.start);
  const auto prev = before.value().first_row(
      [](const sql::Statement& r) { return std::make_pair(r.column_int(0), r.column_double(1)); });
  if (!prev) return prev.failure();
  auto same_number = sql::Statement::prepare(
      db, scoped("SELECT count(*) FROM orbit WHERE mission_id = {mission} AND number = ?1 AND "
                 "id != ?2 AND (id < ?3 OR start < ?4)",
                 mission));
  if (!same_number) return same_number.failure();
  same_number.value().bind(1, std::int64_t{o.number});
  same_number.value().bind(2, std::int64_t{o.id});
  same_number.value().bind(3, std::int64_t{first_new});
  same_number.value().bind(4, o.start);
  const auto again =
      same_number.value().first_row([](const sql::Statement& r) { return r.column_int(0); });
  if (!again) return again.failure();
  std::optional<CounterEventKind> kind;
  const auto number = static_cast<std::int64_t>(o.number);
  if (prev.value() && prev.value()->first >= number) {
    kind = CounterEventKind::kBack;
  } else if (again.value().value_or(0) > 0) {
    kind = CounterEventKind::kRepeat;
  } else if (prev.value()) {
    // One step per nominal period since the orbit before, give or take one.
    const double steps = std::round((o.start - prev.value()->second) / rules.nominal_period_s);
    if (static_cast<double>(number - prev.value()->first) > steps + 1)
      kind = CounterEventKind::kJump;
  }
  if (!kind) return {};
  auto insert = sql::Statement::prepare(
      db, scoped("INSERT INTO orbit_counter_event (orbit_id, mission_id, kind, previous_number, "
                 "number, at, found_at) VALUES (?1, {mission}, ?2, ?3, ?4, ?5, ?6) "
                 "ON CONFLICT (orbit_id) DO NOTHING",
                 mission));
  if (!insert) return insert.failure();
  insert.value().bind(1, std::int64_t{o.id});
  insert.value().bind(2, std::string(counter_event_name(*kind)));
  insert.value().bind(
      3, prev.value() ? std::optional<std::int64_t>(prev.value()->first) : std::nullopt);
  insert.value().bind(4, number);
  insert.value().bind(5, o.start);
  insert.value().bind(6, now_iso());
  return insert.value().run();
}

// Writes one orbit: its row again, or a new row, whose id goes to `found`. The rows
// changed (0 or 1). An orbit whose bounds or data changed has its job due again once
// settled, even where its sample count did not move (an end that moved across a gap
// with no samples in it): its job's mark is cleared.
Result<std::size_t> write_orbit(sql::Database& db, std::int64_t mission, const OrbitRow& o,
                                std::vector<OrbitId>& found, double now_unix) {
  if (o.id) {
    auto u = sql::Statement::prepare(db, kUpdateOrbit);
    if (!u) return u.failure();
    bind_orbit_row(u.value(), o, now_unix);
    u.value().bind(9, std::int64_t{*o.id});
    if (auto x = u.value().run(); !x) return x.failure();
    const auto changed = static_cast<std::size_t>(db.changes());
    if (changed == 0) return changed;
    auto due = sql::Statement::prepare(
        db, "UPDATE job SET data_mark = NULL WHERE orbit_id = ?1 AND state IN ('done', 'failed')");
    if (!due) return due.failure();
    due.value().bind(1, std::int64_t{*o.id});
    if (auto x = due.value().run(); !x) return x.failure();
    return changed;
  }
  auto insert = sql::Statement::prepare(db, scoped(kInsertOrbit, mission));
  if (!insert) return insert.failure();
  bind_orbit_row(insert.value(), o, now_unix);
  const auto id = inserted_id(insert.value());
  if (!id) return id.failure();
  found.push_back(static_cast<OrbitId>(id.value()));
  return std::size_t{1};
}

// An orbit of one number in the dual-unit samples: their first and last times.
struct Span {
  double first, last, first_arg_lat_deg;
};

// The dual samples of number n split into orbits (METHODS §5; docs/store.md, "Orbit
// identity"): one orbit lasts at most longest_s, so samples of one number farther
// apart than that, or past that from the first, are another orbit of that number.
Result<std::vector<Span>> spans_of(const sql::Database& db, std::int64_t mission, std::int64_t n,
                                   double longest_s) {
  auto s = sql::Statement::prepare(
      db, scoped("SELECT time, arg_lat_deg FROM dual_sample WHERE mission_id = {mission} AND "
                 "orbit = ?1 ORDER BY time",
                 mission));
  if (!s) return s.failure();
  s.value().bind(1, n);
  std::vector<Span> spans;
  auto r = s.value().each_row([&](const sql::Statement& row) {
    const double t = row.column_double(0);
    if (spans.empty() || t - spans.back().last > longest_s || t - spans.back().first > longest_s) {
      spans.push_back({t, t, row.column_double(1)});
    } else {
      spans.back().last = t;
    }
  });
  if (!r) return r.failure();
  return spans;
}

// The orbits of one number as they are stored: id and start, in time order.
Result<std::vector<std::pair<OrbitId, double>>> rows_of_number(const sql::Database& db,
                                                               std::int64_t mission,
                                                               std::int64_t n) {
  return all_rows<std::pair<OrbitId, double>>(
      db,
      scoped("SELECT id, start FROM orbit WHERE mission_id = {mission} AND number = ?1 "
             "ORDER BY start",
             mission),
      [](const sql::Statement& r) {
        return std::make_pair(static_cast<OrbitId>(r.column_int(0)), r.column_double(1));
      },
      [&](sql::Statement& st) { st.bind(1, n); });
}

// An orbit found twice that late data has shown to be one: the later-found row goes,
// with its job and counter event (the earlier keeps its id).
Result<void> drop_orbit(sql::Database& db, OrbitId id) {
  for (const char* text :
       {"DELETE FROM job WHERE orbit_id = ?1",
        "DELETE FROM orbit_counter_event WHERE orbit_id = ?1", "DELETE FROM orbit WHERE id = ?1"}) {
    auto s = sql::Statement::prepare(db, text);
    if (!s) return s.failure();
    s.value().bind(1, std::int64_t{id});
    if (auto r = s.value().run(); !r) return r;
  }
  return {};
}

// Orbits of the numbers given, from the dual-unit samples' orbit numbers (METHODS §5):
// each orbit of number n starts at its first dual sample and ends where the next dual
// sample of the mission after its last one is, at most longest_orbit_s after its
// start. The last one ends one nominal period after its start (or just after its last
// sample, if later) once that time has passed by `now_unix`; until then it is open.
// A stored orbit is the one whose start its samples still hold.
Result<std::size_t> write_dual_orbits(sql::Database& db, std::int64_t mission,
                                      const OrbitRules& rules,
                                      const std::set<std::int64_t>& numbers,
                                      std::vector<OrbitId>& found, double now_unix) {
  const double longest = rules.longest_orbit_s;
  auto next_after = sql::Statement::prepare(
      db, scoped("SELECT min(time) FROM dual_sample WHERE mission_id = {mission} AND time > ?1",
                 mission));
  if (!next_after) return next_after.failure();
  std::size_t changed = 0;
  for (const std::int64_t n : numbers) {
    const auto spans = spans_of(db, mission, n, longest);
    if (!spans) return spans.failure();
    const auto rows = rows_of_number(db, mission, n);
    if (!rows) return rows.failure();
    std::vector<bool> matched(rows.value().size(), false);
    for (const Span& sp : spans.value()) {
      std::optional<OrbitId> id;
      for (std::size_t i = 0; i < rows.value().size(); ++i) {
        const auto [row_id, row_start] = rows.value()[i];
        if (matched[i] || row_start < sp.first || row_start > sp.last) continue;
        matched[i] = true;
        if (!id || row_id < *id) {
          if (id) {
            if (auto r = drop_orbit(db, *id); !r) return r.failure();
          }
          id = row_id;
        } else if (auto r = drop_orbit(db, row_id); !r) {
          return r.failure();
        }
      }
      next_after.value().bind(1, sp.last);
      const auto next = next_after.value().first_row(
          [](const sql::Statement& r) { return r.column_optional_double(0); });
      if (!next) return next.failure();
      std::optional<double> end = next.value().value_or(std::nullopt);
      const double nominal_end = sp.first + rules.nominal_period_s;
      if (!end && now_unix >= nominal_end)
        end = std::max(nominal_end, std::nextafter(sp.last, std::numeric_limits<double>::max()));
      if (end) end = std::min(*end, sp.first + longest);
      auto mark =
          samples_in(db, mission, sp.first, end.value_or(std::numeric_limits<double>::infinity()));
      if (!mark) return mark.failure();
      const auto c = write_orbit(db, mission,
                                 {id, n, sp.first, end, sp.first_arg_lat_deg,
                                  sp.first_arg_lat_deg > rules.partial_above_deg, mark.value()},
                                 found, now_unix);
      if (!c) return c.failure();
      changed += c.value();
    }
  }
  return changed;
}

}  // namespace

SqlOrbits::SqlOrbits(sql::Database& db, std::int64_t mission)
    : db_(db),
      mission_(mission),
      by_id_(scoped(std::string("SELECT ") + kOrbitColumns +
                        " FROM orbit WHERE mission_id = {mission} AND id = ?1",
                    mission)) {}

OrbitRecord orbit_of(const sql::Statement& s) {
  OrbitRecord o;
  o.id = static_cast<OrbitId>(s.column_int(0));
  o.number = static_cast<std::uint32_t>(s.column_int(1));
  o.start = s.column_double(2);
  o.end = s.column_optional_double(3);
  o.first_arg_lat_deg = s.column_double(4);
  o.partial = s.column_int(5) != 0;
  o.complete = s.column_int(6) != 0;
  o.data_mark = s.column_int(7);
  o.changed_at = s.column_double(8);
  return o;
}

std::string orbit_label(const OrbitRecord& orbit) {
  return "orbit " + std::to_string(orbit.number) + " (id " + std::to_string(orbit.id) + ", from " +
         format_iso8601(orbit.start) + ")";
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

// The numbers of the clock's orbits that samples of [lo, hi] touch: samples before
// orbit 1's node belong to no orbit; the orbit before the span may have become complete.
std::set<std::int64_t> clock_numbers(const OrbitClock& c, double lo, double hi) {
  auto number_at = [&](double t) {
    return static_cast<std::int64_t>(std::floor((t - c.node_unix) / c.period_s)) + 1;
  };
  std::set<std::int64_t> numbers;
  for (std::int64_t n = std::max<std::int64_t>(1, number_at(lo) - 1); n <= number_at(hi); ++n)
    numbers.insert(n);
  return numbers;
}

// Orbits of the numbers given, by the clock (METHODS §5, without dual-unit samples):
// orbit n is [node + (n - 1) P, node + n P); it is complete once a sample after its end
// is stored or its end has passed by `now_unix`, partial when its first sample is past
// partial_above_deg of the orbit.
Result<std::size_t> write_clock_orbits(sql::Database& db, std::int64_t mission,
                                       const OrbitRules& rules,
                                       const std::set<std::int64_t>& numbers,
                                       std::vector<OrbitId>& found, double now_unix) {
  const OrbitClock& c = *rules.clock;
  std::size_t changed = 0;
  for (const std::int64_t n : numbers) {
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
    // A number of the clock is one time span: its row, if any, is its orbit.
    const auto rows = rows_of_number(db, mission, n);
    if (!rows) return rows.failure();
    std::optional<OrbitId> id;
    if (!rows.value().empty()) id = rows.value().front().first;
    auto r = write_orbit(
        db, mission,
        {id, n, start, later.value() || now_unix >= end ? std::optional<double>(end) : std::nullopt,
         arg_lat, arg_lat > rules.partial_above_deg, mark.value()},
        found, now_unix);
    if (!r) return r.failure();
    changed += r.value();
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
  // And the open orbits whose nominal end has passed since, new data or not.
  auto numbers = numbers_due(db, mission_, rules.nominal_period_s, now_unix);
  if (!numbers) return numbers.failure();
  if (!span.value() && numbers.value().empty()) return std::size_t{0};  // nothing new
  if (const auto& sp = span.value()) {
    auto touched = rules.clock
                       ? Result<std::set<std::int64_t>>(clock_numbers(*rules.clock, sp->lo, sp->hi))
                       : numbers_touched(db, mission_, sp->lo, sp->hi, rules.longest_orbit_s);
    if (!touched) return touched.failure();
    numbers.value().insert(touched.value().begin(), touched.value().end());
  }
  std::vector<OrbitId> found;
  const auto changed =
      rules.clock ? write_clock_orbits(db, mission_, rules, numbers.value(), found, now_unix)
                  : write_dual_orbits(db, mission_, rules, numbers.value(), found, now_unix);
  if (!changed) return changed.failure();
  // What the counter did at each new orbit, now that every orbit is in place: in time
  // order, so that each is judged against those before it.
  std::vector<OrbitRecord> new_orbits;
  for (const OrbitId id : found) {
    auto o = find(id);
    if (!o) return o.failure();
    if (o.value()) new_orbits.push_back(*o.value());  // a merge may have dropped it
  }
  std::sort(new_orbits.begin(), new_orbits.end(),
            [](const OrbitRecord& a, const OrbitRecord& b) { return a.start < b.start; });
  for (const OrbitRecord& o : new_orbits) {
    if (auto r = note_counter_event(db, mission_, o, *std::min_element(found.begin(), found.end()),
                                    rules);
        !r)
      return r.failure();
  }
  if (span.value()) {
    auto mark_seen = sql::Statement::prepare(
        db, scoped("UPDATE mission SET orbits_seq = ?1 WHERE id = {mission}", mission_));
    if (!mark_seen) return mark_seen.failure();
    mark_seen.value().bind(1, span.value()->newest);
    if (auto x = mark_seen.value().run(); !x) return x.failure();
  }
  if (auto x = tx.commit(); !x) return x.failure();
  return changed.value();
}

Result<std::vector<OrbitRecord>> SqlOrbits::all() const {
  return all_rows<OrbitRecord>(
      db_,
      scoped(std::string("SELECT ") + kOrbitColumns +
                 " FROM orbit WHERE mission_id = {mission} ORDER BY start, id",
             mission_),
      orbit_of);
}

Result<std::optional<OrbitRecord>> SqlOrbits::find(OrbitId id) const {
  auto s = by_id_.get(db_);
  if (!s) return s.failure();
  s.value()->bind(1, std::int64_t{id});
  return s.value()->first_row(orbit_of);
}

Result<std::vector<OrbitRecord>> SqlOrbits::numbered(std::uint32_t number) const {
  return all_rows<OrbitRecord>(
      db_,
      scoped(std::string("SELECT ") + kOrbitColumns +
                 " FROM orbit WHERE mission_id = {mission} AND number = ?1 ORDER BY start",
             mission_),
      orbit_of, [&](sql::Statement& s) { s.bind(1, std::int64_t{number}); });
}

Result<std::vector<OrbitRecord>> SqlOrbits::page(std::optional<double> from,
                                                 std::optional<double> to,
                                                 std::optional<double> after_start,
                                                 std::size_t limit, bool newest_first) const {
  const char* order = newest_first ? " AND start < ?3 ORDER BY start DESC LIMIT ?4"
                                   : " AND start > ?3 ORDER BY start LIMIT ?4";
  const double no_cursor = newest_first ? std::numeric_limits<double>::infinity()
                                        : -std::numeric_limits<double>::infinity();
  return all_rows<OrbitRecord>(db_,
                               scoped(std::string("SELECT ") + kOrbitColumns +
                                          " FROM orbit WHERE mission_id = {mission} AND "
                                          "start >= ?1 AND start < ?2" +
                                          order,
                                      mission_),
                               orbit_of, [&](sql::Statement& s) {
                                 s.bind(1, from.value_or(-std::numeric_limits<double>::infinity()));
                                 s.bind(2, to.value_or(std::numeric_limits<double>::infinity()));
                                 s.bind(3, after_start.value_or(no_cursor));
                                 s.bind(4, static_cast<std::int64_t>(limit));
                               });
}

Result<std::vector<CounterEvent>> SqlOrbits::counter_events() const {
  return all_rows<CounterEvent>(
      db_,
      scoped("SELECT orbit_id, kind, previous_number, number, at, found_at FROM "
             "orbit_counter_event WHERE mission_id = {mission} ORDER BY at",
             mission_),
      [](const sql::Statement& r) {
        CounterEvent e;
        e.orbit_id = static_cast<OrbitId>(r.column_int(0));
        // The schema's CHECK admits only the three names.
        e.kind = parse_counter_event_kind(r.column_text(1)).value_or(CounterEventKind::kBack);
        if (const auto p = r.column_optional_int(2))
          e.previous_number = static_cast<std::uint32_t>(*p);
        e.number = static_cast<std::uint32_t>(r.column_int(3));
        e.at = r.column_double(4);
        e.found_at = r.column_text(5);
        return e;
      });
}

}  // namespace staracc::store
