// Orbits (METHODS §5) and the per-orbit jobs, in the store.

#include <limits>
#include <set>

#include "sqlite.hpp"
#include "staracc/core/time.hpp"
#include "store_impl.hpp"

namespace staracc::store {
namespace {

// Samples of every kind stored in [from, to): what a job of the orbit would read. Per
// unit, so that each count is a range of the (unit_id, time) primary key.
Result<std::int64_t> samples_in(const sql::Database& db, double from, double to) {
  std::int64_t n = 0;
  auto count = [&](const std::string& text, std::optional<std::int64_t> unit) -> Result<bool> {
    auto s = sql::Statement::prepare(db, text);
    if (!s) return Error{s.error()};
    s.value().bind(1, from);
    s.value().bind(2, to);
    if (unit) s.value().bind(3, *unit);
    auto row = s.value().step();
    if (!row) return Error{row.error()};
    n += s.value().column_int(0);
    return true;
  };
  auto units = sql::Statement::prepare(db, "SELECT id FROM unit");
  if (!units) return Error{units.error()};
  std::vector<std::int64_t> ids;
  while (true) {
    auto row = units.value().step();
    if (!row) return Error{row.error()};
    if (!row.value()) break;
    ids.push_back(units.value().column_int(0));
  }
  for (std::int64_t id : ids) {
    for (const char* table : {"attitude_sample", "aux_sample"}) {
      auto r = count(std::string("SELECT count(*) FROM ") + table + " WHERE unit_id = ?3 AND time >= ?1 AND time < ?2", id);
      if (!r) return Error{r.error()};
    }
  }
  auto r = count("SELECT count(*) FROM dual_sample WHERE time >= ?1 AND time < ?2", std::nullopt);
  if (!r) return Error{r.error()};
  return n;
}

// One query's single integer (or nothing when its row or value is null).
std::optional<std::int64_t> scalar(const sql::Database& db, const std::string& text,
                                   std::initializer_list<double> params) {
  auto s = sql::Statement::prepare(db, text);
  if (!s) return std::nullopt;
  int i = 1;
  for (double p : params) s.value().bind(i++, p);
  auto row = s.value().step();
  if (!row || !row.value() || s.value().column_is_null(0)) return std::nullopt;
  return s.value().column_int(0);
}


JobRecord job_of(const sql::Statement& s) {
  JobRecord j;
  j.orbit = static_cast<std::uint32_t>(s.column_int(0));
  j.state = s.column_text(1);
  j.reason = s.column_text(2);
  j.queued_at = s.column_text(3);
  j.started_at = s.column_text(4);
  j.finished_at = s.column_text(5);
  j.runs = static_cast<int>(s.column_int(6));
  if (!s.column_is_null(7)) j.data_mark = s.column_int(7);
  if (!s.column_is_null(8)) j.duration_s = s.column_double(8);
  j.result_json = s.column_text(9);
  return j;
}

// A statement prepared on first use and kept (empty when it cannot be prepared).
std::optional<sql::Statement>& cached(const sql::Database& db, std::optional<sql::Statement>& slot,
                                      const std::string& text) {
  if (!slot) {
    auto s = sql::Statement::prepare(db, text);
    if (s) slot.emplace(std::move(s).value());
  }
  return slot;
}

constexpr const char* kJobColumns =
    "orbit, state, reason, queued_at, started_at, finished_at, runs, data_mark, duration_s, result";

}  // namespace

OrbitRecord orbit_of(const sql::Statement& s) {
  OrbitRecord o;
  o.number = static_cast<std::uint32_t>(s.column_int(0));
  o.start = s.column_double(1);
  if (!s.column_is_null(2)) o.end = s.column_double(2);
  o.first_arg_lat_deg = s.column_double(3);
  o.partial = s.column_int(4) != 0;
  o.complete = s.column_int(5) != 0;
  o.data_mark = s.column_int(6);
  o.changed_at = s.column_double(7);
  return o;
}

Result<std::size_t> Store::refresh_orbits(double partial_above_deg, double now_unix) {
  sql::Database& db = impl_->db;
  if (now_unix == 0) {
    now_unix = unix_now();
  }
  // The reads and the writes in one IMMEDIATE transaction: a read snapshot that turns
  // into a write after the store writer has committed fails at once ("database is
  // locked", SQLITE_BUSY_SNAPSHOT) instead of waiting its turn.
  sql::Transaction tx(db);
  if (auto r = tx.begin(sql::Transaction::kImmediate); !r) return Error{r.error()};
  // Only the orbits that the batches committed since the last refresh touched: every
  // committed batch logs the span of sample times it stored (commit_log).
  const std::int64_t seen = scalar(db, "SELECT value FROM meta WHERE key = 'orbits_seq'", {}).value_or(0);
  auto span = sql::Statement::prepare(
      db, "SELECT max(seq), min(min_time), max(max_time) FROM commit_log WHERE seq > ?1");
  if (!span) return Error{span.error()};
  span.value().bind(1, seen);
  auto row = span.value().step();
  if (!row) return Error{row.error()};
  if (span.value().column_is_null(0)) return std::size_t{0};  // nothing new
  const std::int64_t newest = span.value().column_int(0);
  const double lo = span.value().column_double(1), hi = span.value().column_double(2);
  span.value().reset();

  // The orbit numbers to look at again: those with dual samples in the span, those
  // whose interval holds any of it, and the one before them (its end may move).
  std::set<std::int64_t> numbers;
  auto collect = [&](const std::string& text) -> Result<bool> {
    auto s = sql::Statement::prepare(db, text);
    if (!s) return Error{s.error()};
    s.value().bind(1, lo);
    s.value().bind(2, hi);
    while (true) {
      auto r = s.value().step();
      if (!r) return Error{r.error()};
      if (!r.value()) return true;
      numbers.insert(s.value().column_int(0));
    }
  };
  if (auto r = collect("SELECT DISTINCT orbit FROM dual_sample WHERE time >= ?1 AND time <= ?2"); !r) return Error{r.error()};
  if (auto r = collect("SELECT number FROM orbit WHERE start <= ?2 AND (end IS NULL OR end > ?1)"); !r) return Error{r.error()};
  if (!numbers.empty()) {
    if (auto prev = scalar(db, "SELECT max(orbit) FROM dual_sample WHERE orbit < ?1",
                           {static_cast<double>(*numbers.begin())})) {
      numbers.insert(*prev);
    }
  }

  auto first_of = sql::Statement::prepare(
      db, "SELECT time, arg_lat_deg FROM dual_sample WHERE orbit = ?1 ORDER BY time LIMIT 1");
  auto next_of = sql::Statement::prepare(
      db, "SELECT orbit FROM dual_sample WHERE orbit > ?1 ORDER BY orbit LIMIT 1");
  auto upsert = sql::Statement::prepare(
      db, "INSERT INTO orbit (number, start, end, first_arg_lat_deg, partial, complete, data_mark, changed_at) "
          "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8) "
          "ON CONFLICT (number) DO UPDATE SET "
          "changed_at = CASE WHEN data_mark != excluded.data_mark OR end IS NOT excluded.end "
          "OR start != excluded.start THEN excluded.changed_at ELSE changed_at END, "
          "start = excluded.start, end = excluded.end, first_arg_lat_deg = excluded.first_arg_lat_deg, "
          "partial = excluded.partial, complete = excluded.complete, data_mark = excluded.data_mark "
          "WHERE data_mark != excluded.data_mark OR end IS NOT excluded.end OR start != excluded.start "
          "OR complete != excluded.complete");
  auto mark_seen = sql::Statement::prepare(
      db, "INSERT INTO meta (key, value) VALUES ('orbits_seq', ?1) ON CONFLICT (key) DO UPDATE SET value = excluded.value");
  for (auto* st : {&first_of, &next_of, &upsert, &mark_seen}) {
    if (!*st) return Error{st->error()};
  }
  // The first dual sample of orbit n: its start (METHODS §5).
  auto first = [&](std::int64_t n) -> std::optional<std::pair<double, double>> {
    auto& f = first_of.value();
    f.bind(1, n);
    auto r = f.step();
    std::optional<std::pair<double, double>> out;
    if (r && r.value()) out = std::make_pair(f.column_double(0), f.column_double(1));
    f.reset();
    return out;
  };

  std::size_t changed = 0;
  for (std::int64_t n : numbers) {
    const auto start = first(n);
    if (!start) continue;  // no dual sample of this number
    // It ends where the next orbit received starts; the last one is still open.
    auto& nx = next_of.value();
    nx.bind(1, n);
    auto r = nx.step();
    std::optional<double> end;
    if (r && r.value()) {
      const auto next_start = first(nx.column_int(0));
      if (next_start) end = next_start->first;
    }
    nx.reset();
    auto mark = samples_in(db, start->first, end.value_or(std::numeric_limits<double>::infinity()));
    if (!mark) return make_error(mark.error());
    auto& u = upsert.value();
    u.bind(1, n);
    u.bind(2, start->first);
    end ? u.bind(3, *end) : u.bind_null(3);
    u.bind(4, start->second);
    u.bind(5, std::int64_t{start->second > partial_above_deg ? 1 : 0});
    u.bind(6, std::int64_t{end ? 1 : 0});
    u.bind(7, mark.value());
    u.bind(8, now_unix);
    if (auto x = run_once(u); !x) return make_error(x.error());
    changed += static_cast<std::size_t>(db.changes());
  }
  mark_seen.value().bind(1, newest);
  if (auto x = run_once(mark_seen.value()); !x) return make_error(x.error());
  if (auto x = tx.commit(); !x) return Error{x.error()};
  return changed;
}

std::vector<OrbitRecord> Store::orbits() const {
  std::vector<OrbitRecord> out;
  auto s = sql::Statement::prepare(impl_->db, std::string("SELECT ") + kOrbitColumns + " FROM orbit ORDER BY number");
  if (!s) return out;
  while (true) {
    auto row = s.value().step();
    if (!row || !row.value()) break;
    out.push_back(orbit_of(s.value()));
  }
  return out;
}

std::optional<OrbitRecord> Store::orbit(std::uint32_t number) const {
  auto& s = cached(impl_->db, impl_->orbit_by_number,
                   std::string("SELECT ") + kOrbitColumns + " FROM orbit WHERE number = ?1");
  if (!s) return std::nullopt;
  s->bind(1, std::int64_t{number});
  auto row = s->step();
  std::optional<OrbitRecord> out;
  if (row && row.value()) out = orbit_of(*s);
  s->reset();
  return out;
}

Result<std::size_t> Store::queue_settled_jobs(double settle_s, double now_unix) {
  sql::Database& db = impl_->db;
  auto s = sql::Statement::prepare(
      db, "INSERT INTO job (orbit, state, queued_at) "
          "SELECT o.number, 'queued', ?1 FROM orbit o LEFT JOIN job j ON j.orbit = o.number "
          "WHERE o.complete = 1 AND o.changed_at <= ?2 "
          "AND (j.orbit IS NULL OR (j.state IN ('done', 'failed') AND j.data_mark IS NOT o.data_mark)) "
          "ON CONFLICT (orbit) DO UPDATE SET state = 'queued', queued_at = excluded.queued_at, reason = NULL");
  if (!s) return Error{s.error()};
  s.value().bind(1, now_iso());
  s.value().bind(2, now_unix - settle_s);
  if (auto r = run_once(s.value()); !r) return Error{r.error()};
  return static_cast<std::size_t>(db.changes());
}

Result<bool> Store::queue_job(std::uint32_t orbit_number) {
  if (!orbit(orbit_number)) return false;
  auto s = sql::Statement::prepare(
      impl_->db, "INSERT INTO job (orbit, state, queued_at) VALUES (?1, 'queued', ?2) "
                 "ON CONFLICT (orbit) DO UPDATE SET state = 'queued', queued_at = excluded.queued_at, "
                 "reason = NULL WHERE state != 'running'");
  if (!s) return Error{s.error()};
  s.value().bind(1, std::int64_t{orbit_number});
  s.value().bind(2, now_iso());
  if (auto r = run_once(s.value()); !r) return Error{r.error()};
  return true;
}

Result<std::size_t> Store::requeue_interrupted() {
  auto r = impl_->db.exec("UPDATE job SET state = 'queued' WHERE state = 'running'");
  if (!r) return Error{r.error()};
  return static_cast<std::size_t>(impl_->db.changes());
}

std::optional<JobRecord> Store::claim_job() {
  auto s = sql::Statement::prepare(
      impl_->db, std::string("UPDATE job SET state = 'running', started_at = ?1, runs = runs + 1 "
                             "WHERE orbit = (SELECT orbit FROM job WHERE state = 'queued' "
                             "ORDER BY queued_at, orbit LIMIT 1) RETURNING ") + kJobColumns);
  if (!s) return std::nullopt;
  s.value().bind(1, now_iso());
  auto row = s.value().step();
  if (!row || !row.value()) return std::nullopt;
  JobRecord j = job_of(s.value());
  (void)s.value().step();  // finish the statement so the update is complete
  return j;
}

Result<bool> Store::finish_job(std::uint32_t orbit_number, std::int64_t data_mark,
                               const std::string& result_json, double duration_s) {
  auto s = sql::Statement::prepare(
      impl_->db, "UPDATE job SET state = 'done', finished_at = ?1, data_mark = ?2, result = ?3, "
                 "duration_s = ?4, reason = NULL, evaluated = 0 WHERE orbit = ?5");
  if (!s) return Error{s.error()};
  s.value().bind(1, now_iso());
  s.value().bind(2, data_mark);
  s.value().bind(3, result_json);
  s.value().bind(4, duration_s);
  s.value().bind(5, std::int64_t{orbit_number});
  return run_once(s.value());
}

Result<bool> Store::fail_job(std::uint32_t orbit_number, const std::string& reason, double duration_s) {
  auto s = sql::Statement::prepare(
      impl_->db, "UPDATE job SET state = 'failed', finished_at = ?1, reason = ?2, duration_s = ?3, "
                 "evaluated = 0 WHERE orbit = ?4");
  if (!s) return Error{s.error()};
  s.value().bind(1, now_iso());
  s.value().bind(2, reason);
  s.value().bind(3, duration_s);
  s.value().bind(4, std::int64_t{orbit_number});
  return run_once(s.value());
}

Result<std::vector<JobRecord>> Store::unevaluated_jobs() const {
  auto s = sql::Statement::prepare(impl_->db, std::string("SELECT ") + kJobColumns +
                                                  " FROM job WHERE evaluated = 0 AND state IN ('done', 'failed') "
                                                  "ORDER BY orbit");
  if (!s) return Error{s.error()};
  std::vector<JobRecord> out;
  while (true) {
    auto row = s.value().step();
    if (!row) return Error{row.error()};
    if (!row.value()) return out;
    out.push_back(job_of(s.value()));
  }
}

std::vector<JobRecord> Store::jobs() const {
  std::vector<JobRecord> out;
  auto s = sql::Statement::prepare(impl_->db, std::string("SELECT ") + kJobColumns + " FROM job ORDER BY orbit");
  if (!s) return out;
  while (true) {
    auto row = s.value().step();
    if (!row || !row.value()) break;
    out.push_back(job_of(s.value()));
  }
  return out;
}

std::optional<JobRecord> Store::job(std::uint32_t orbit_number) const {
  auto& s = cached(impl_->db, impl_->job_by_orbit, std::string("SELECT ") + kJobColumns + " FROM job WHERE orbit = ?1");
  if (!s) return std::nullopt;
  s->bind(1, std::int64_t{orbit_number});
  auto row = s->step();
  std::optional<JobRecord> out;
  if (row && row.value()) out = job_of(*s);
  s->reset();
  return out;
}

std::map<std::string, std::int64_t> Store::job_counts() const {
  std::map<std::string, std::int64_t> out;
  auto s = sql::Statement::prepare(impl_->db, "SELECT state, count(*) FROM job GROUP BY state");
  if (!s) return out;
  while (true) {
    auto row = s.value().step();
    if (!row || !row.value()) break;
    out[s.value().column_text(0)] = s.value().column_int(1);
  }
  return out;
}

}  // namespace staracc::store
