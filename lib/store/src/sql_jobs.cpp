// SPDX-License-Identifier: Apache-2.0
// The job queue: one row per orbit, claimed with one atomic UPDATE.

#include <unistd.h>

#include <array>

#include "repositories.hpp"

namespace staracc::store {

const std::string& this_worker() {
  static const std::string name = [] {
    std::array<char, 256> host{};
    if (gethostname(host.data(), host.size() - 1) != 0) host = {'?'};
    // The start time tells apart two lives of one pid.
    return std::string(host.data()) + ":" + std::to_string(getpid()) + ":" +
           std::to_string(static_cast<std::int64_t>(unix_now() * 1e6));
  }();
  return name;
}

namespace {

JobRecord job_of(const sql::Statement& s) {
  JobRecord j;
  j.orbit_id = static_cast<OrbitId>(s.column_int(0));
  // The schema's CHECK constraint admits only the four names.
  j.state = parse_job_state(s.column_text(1)).value_or(JobState::kFailed);
  j.reason = s.column_text(2);
  j.queued_at = s.column_text(3);
  j.started_at = s.column_text(4);
  j.finished_at = s.column_text(5);
  j.runs = static_cast<int>(s.column_int(6));
  j.data_mark = s.column_optional_int(7);
  j.duration_s = s.column_optional_double(8);
  j.result_json = s.column_text(9);
  j.leased_by = s.column_text(10);
  j.lease_until = s.column_optional_double(11);
  return j;
}

constexpr const char* kJobColumns =
    "orbit_id, state, reason, queued_at, started_at, finished_at, runs, data_mark, duration_s, "
    "result, "
    "leased_by, lease_until";

}  // namespace

SqlJobs::SqlJobs(sql::Database& db, std::int64_t mission)
    : db_(db),
      mission_(mission),
      by_orbit_(scoped(std::string("SELECT ") + kJobColumns +
                           " FROM job WHERE mission_id = {mission} AND orbit_id = ?1",
                       mission)) {}

namespace {

// Runs a statement that queues jobs of the orbits settled by `now_unix` (?1 the queue
// time, ?2 the latest change a settled orbit may have): how many it queued.
Result<std::size_t> queue_jobs(sql::Database& db, const std::string& text, double settle_s,
                               double now_unix) {
  auto s = sql::Statement::prepare(db, text);
  if (!s) return s.failure();
  s.value().bind(1, now_iso());
  s.value().bind(2, now_unix - settle_s);
  if (auto r = s.value().run(); !r) return r.failure();
  return static_cast<std::size_t>(db.changes());
}

}  // namespace

Result<std::size_t> SqlJobs::queue_settled(double settle_s, double now_unix) {
  return queue_jobs(
      db_,
      scoped("INSERT INTO job (orbit_id, mission_id, state, queued_at) "
             "SELECT o.id, o.mission_id, 'queued', ?1 FROM orbit o LEFT JOIN job j "
             "ON j.orbit_id = o.id "
             "WHERE o.mission_id = {mission} AND o.complete = 1 AND o.changed_at <= ?2 "
             "AND (j.orbit_id IS NULL OR (j.state IN ('done', 'failed') AND j.data_mark IS "
             "DISTINCT FROM o.data_mark)) "
             "ON CONFLICT (orbit_id) DO UPDATE SET state = 'queued', "
             "queued_at = excluded.queued_at, reason = NULL",
             mission_),
      settle_s, now_unix);
}

Result<std::size_t> SqlJobs::queue_all_settled(double settle_s, double now_unix) {
  return queue_jobs(
      db_,
      scoped("INSERT INTO job (orbit_id, mission_id, state, queued_at) "
             "SELECT id, mission_id, 'queued', ?1 FROM orbit "
             "WHERE mission_id = {mission} AND complete = 1 AND changed_at <= ?2 "
             "ON CONFLICT (orbit_id) DO UPDATE SET state = 'queued', "
             "queued_at = excluded.queued_at, reason = NULL WHERE job.state != 'running'",
             mission_),
      settle_s, now_unix);
}

Result<std::optional<JobRecord>> SqlJobs::queue(OrbitId orbit) {
  // Only for an orbit the store has; a job is never without its orbit (the foreign
  // key), so no job after this means no such orbit.
  auto s = sql::Statement::prepare(
      db_, scoped("INSERT INTO job (orbit_id, mission_id, state, queued_at) "
                  "SELECT ?1, {mission}, 'queued', ?2 WHERE EXISTS (SELECT 1 FROM orbit "
                  "WHERE mission_id = {mission} AND id = ?1) "
                  "ON CONFLICT (orbit_id) DO UPDATE SET state = 'queued', "
                  "queued_at = excluded.queued_at, reason = NULL WHERE job.state != 'running'",
                  mission_));
  if (!s) return s.failure();
  s.value().bind(1, std::int64_t{orbit});
  s.value().bind(2, now_iso());
  if (auto r = s.value().run(); !r) return r.failure();
  return find(orbit);
}

Result<std::size_t> SqlJobs::requeue_interrupted() {
  // A job without a lease was left by a version before leases (8).
  auto s = sql::Statement::prepare(
      db_, scoped("UPDATE job SET state = 'queued', leased_by = NULL, lease_until = NULL "
                  "WHERE mission_id = {mission} AND state = 'running' "
                  "AND (lease_until IS NULL OR lease_until < ?1)",
                  mission_));
  if (!s) return s.failure();
  s.value().bind(1, unix_now());
  if (auto r = s.value().run(); !r) return r.failure();
  return static_cast<std::size_t>(db_.changes());
}

Result<std::optional<JobRecord>> SqlJobs::claim(double lease_s) {
  // SQLite runs one writer at a time, so the job the subquery picks is this worker's.
  // On PostgreSQL two workers may pick the same one at once: the row lock, skipping
  // rows another worker holds, makes each take a different one, and the outer WHERE
  // checks again what the subquery chose. Queued jobs first, in the order they were
  // queued (the job_claim index), then those whose holder's lease has run out.
  const char* lock = db_.dialect() == sql::Dialect::kPostgres ? " FOR UPDATE SKIP LOCKED" : "";
  const std::string claimable[] = {
      "mission_id = {mission} AND state = 'queued'",
      "mission_id = {mission} AND state = 'running' AND lease_until < ?4",
  };
  const std::string order[] = {"queued_at, orbit_id", "lease_until, orbit_id"};
  const double now = unix_now();
  for (int k = 0; k < 2; ++k) {
    auto s = sql::Statement::prepare(
        db_, scoped("UPDATE job SET state = 'running', started_at = ?1, runs = runs + 1, "
                    "leased_by = ?2, lease_until = ?3 WHERE " +
                        claimable[k] + " AND orbit_id = (SELECT orbit_id FROM job WHERE " +
                        claimable[k] + " ORDER BY " + order[k] + " LIMIT 1" + lock +
                        ") RETURNING " + kJobColumns,
                    mission_));
    if (!s) return s.failure();
    s.value().bind(1, now_iso());
    s.value().bind(2, this_worker());
    s.value().bind(3, now + lease_s);
    if (k == 1) s.value().bind(4, now);
    // first_row resets the statement, which completes the update.
    auto claimed = s.value().first_row(job_of);
    if (!claimed || claimed.value()) return claimed;
  }
  return std::optional<JobRecord>{};
}

Result<std::size_t> SqlJobs::renew_leases(double lease_s) {
  auto s = sql::Statement::prepare(
      db_, "UPDATE job SET lease_until = ?1 WHERE state = 'running' AND leased_by = ?2");
  if (!s) return s.failure();
  s.value().bind(1, unix_now() + lease_s);
  s.value().bind(2, this_worker());
  if (auto r = s.value().run(); !r) return r.failure();
  return static_cast<std::size_t>(db_.changes());
}

namespace {

// The outcome of a claim is stored only while that claim holds the job: its run
// number (runs) is the fence.
Result<void> store_outcome(sql::Database& db, sql::Statement& s, const JobRecord& claimed) {
  if (auto r = s.run(); !r) return r;
  if (db.changes() == 1) return {};
  return make_error("the job of orbit @" + std::to_string(claimed.orbit_id) + " (run " +
                    std::to_string(claimed.runs) +
                    ") lost its lease and was claimed again; its outcome is not stored");
}

}  // namespace

Result<void> SqlJobs::finish(const JobRecord& claimed, std::int64_t data_mark,
                             const std::string& result_json, double duration_s) {
  auto s = sql::Statement::prepare(
      db_, scoped("UPDATE job SET state = 'done', finished_at = ?1, data_mark = ?2, result = ?3, "
                  "duration_s = ?4, reason = NULL, evaluated = 0, leased_by = NULL, "
                  "lease_until = NULL "
                  "WHERE mission_id = {mission} AND orbit_id = ?5 AND state = 'running' AND "
                  "runs = ?6",
                  mission_));
  if (!s) return s.failure();
  s.value().bind(1, now_iso());
  s.value().bind(2, data_mark);
  s.value().bind(3, result_json);
  s.value().bind(4, duration_s);
  s.value().bind(5, std::int64_t{claimed.orbit_id});
  s.value().bind(6, std::int64_t{claimed.runs});
  return store_outcome(db_, s.value(), claimed);
}

Result<void> SqlJobs::fail(const JobRecord& claimed, const std::string& reason, double duration_s) {
  auto s = sql::Statement::prepare(
      db_, scoped("UPDATE job SET state = 'failed', finished_at = ?1, reason = ?2, "
                  "duration_s = ?3, evaluated = 0, leased_by = NULL, lease_until = NULL "
                  "WHERE mission_id = {mission} AND orbit_id = ?4 AND state = 'running' AND "
                  "runs = ?5",
                  mission_));
  if (!s) return s.failure();
  s.value().bind(1, now_iso());
  s.value().bind(2, reason);
  s.value().bind(3, duration_s);
  s.value().bind(4, std::int64_t{claimed.orbit_id});
  s.value().bind(5, std::int64_t{claimed.runs});
  return store_outcome(db_, s.value(), claimed);
}

Result<std::vector<JobRecord>> SqlJobs::unevaluated() const {
  return all_rows<JobRecord>(
      db_,
      scoped(std::string("SELECT ") + kJobColumns +
                 " FROM job WHERE mission_id = {mission} AND evaluated = 0 AND state IN "
                 "('done', 'failed') ORDER BY (SELECT start FROM orbit WHERE id = job.orbit_id)",
             mission_),
      job_of);
}

Result<std::vector<JobRecord>> SqlJobs::all() const {
  return all_rows<JobRecord>(db_,
                             scoped(std::string("SELECT ") + kJobColumns +
                                        " FROM job WHERE mission_id = {mission} ORDER BY "
                                        "(SELECT start FROM orbit WHERE id = job.orbit_id)",
                                    mission_),
                             job_of);
}

Result<std::optional<JobRecord>> SqlJobs::find(OrbitId orbit) const {
  auto s = by_orbit_.get(db_);
  if (!s) return s.failure();
  s.value()->bind(1, std::int64_t{orbit});
  return s.value()->first_row(job_of);
}

Result<std::vector<JobRecord>> SqlJobs::latest_done(std::size_t limit) const {
  // Backwards along the orbits' starts: the complete ones whose job is done.
  return all_rows<JobRecord>(
      db_,
      scoped("SELECT j.orbit_id, j.state, j.reason, j.queued_at, j.started_at, "
             "j.finished_at, j.runs, j.data_mark, j.duration_s, j.result, j.leased_by, "
             "j.lease_until FROM orbit o JOIN job j ON j.orbit_id = o.id "
             "WHERE o.mission_id = {mission} AND o.complete = 1 AND j.state = 'done' "
             "ORDER BY o.start DESC LIMIT ?1",
             mission_),
      job_of, [&](sql::Statement& st) { st.bind(1, static_cast<std::int64_t>(limit)); });
}

Result<std::map<JobState, std::int64_t>> SqlJobs::counts() const {
  return counts_of(
      db_,
      scoped("SELECT state, count(*) FROM job WHERE mission_id = {mission} GROUP BY state",
             mission_),
      parse_job_state);
}

}  // namespace staracc::store
