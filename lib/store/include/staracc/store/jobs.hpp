// SPDX-License-Identifier: Apache-2.0
#pragma once
// The job queue of the store: one accuracy job per orbit, claimed by any number of
// workers in any number of processes, each claim one atomic UPDATE. A claimed job is
// leased to its process (this_worker()) for a while; the process renews the lease as
// long as it runs the job, and a job whose lease ran out (its process died, or its
// host) is claimed again by another. Clocks of the hosts are assumed in step (NTP).

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "staracc/core/result.hpp"
#include "staracc/store/orbits.hpp"

namespace staracc::store {

enum class JobState : std::uint8_t { kQueued, kRunning, kDone, kFailed };
// "queued", "running", "done", "failed": the names in the database and the API.
std::string_view job_state_name(JobState state);
std::optional<JobState> parse_job_state(std::string_view name);

// The accuracy job of one orbit.
struct JobRecord {
  OrbitId orbit_id = 0;  // OrbitRecord::id
  JobState state = JobState::kQueued;
  std::string reason, queued_at, started_at, finished_at;
  int runs = 0;                       // claims so far; the running claim's number fences its result
  std::string leased_by;              // the process that holds it while running
  std::optional<double> lease_until;  // unix seconds
  std::optional<std::int64_t> data_mark;
  std::optional<double> duration_s;
  std::string result_json;
};

// This process as a job's holder: "host:pid:start", unique across the hosts of a
// store and the lifetimes of a pid.
const std::string& this_worker();

// How long a claim holds a job when its holder does not renew it.
inline constexpr double kDefaultLeaseS = 30;

class JobQueue {
 public:
  virtual ~JobQueue() = default;

  // Queues the job of every complete orbit whose data has not changed for `settle_s`
  // and whose last run did not see its current data (new orbits, and late data).
  virtual Result<std::size_t> queue_settled(double settle_s, double now_unix) = 0;
  // Queues the job of every complete orbit whose data has not changed for `settle_s`
  // again, whatever data its last run saw (after a change of method or dictionary);
  // a running job is left to finish. How many were queued.
  virtual Result<std::size_t> queue_all_settled(double settle_s, double now_unix) = 0;
  // Queues one orbit's job again (reprocess): the job, or nothing when there is no
  // such orbit.
  virtual Result<std::optional<JobRecord>> queue(OrbitId orbit) = 0;
  // Jobs left running whose lease has run out (their process died) are queued again.
  virtual Result<std::size_t> requeue_interrupted() = 0;
  // The oldest queued job, or else the oldest running one whose lease has run out,
  // now running and leased to this process for `lease_s`; nothing when there is none.
  virtual Result<std::optional<JobRecord>> claim(double lease_s) = 0;
  Result<std::optional<JobRecord>> claim() { return claim(kDefaultLeaseS); }
  // Renews for `lease_s` the lease of every job this process runs; how many.
  virtual Result<std::size_t> renew_leases(double lease_s) = 0;
  // Stores the outcome of the claim `claimed`: an error, and nothing stored, when that
  // claim's lease was lost and the job claimed again since.
  virtual Result<void> finish(const JobRecord& claimed, std::int64_t data_mark,
                              const std::string& result_json, double duration_s) = 0;
  virtual Result<void> fail(const JobRecord& claimed, const std::string& reason,
                            double duration_s) = 0;

  virtual Result<std::vector<JobRecord>> all() const = 0;
  virtual Result<std::optional<JobRecord>> find(OrbitId orbit) const = 0;
  // Jobs done or failed whose alert evaluation has not been stored, in orbit time order.
  virtual Result<std::vector<JobRecord>> unevaluated() const = 0;
  // The done jobs of the newest complete orbits, newest first, at most `limit`: what
  // the console shows first, and where /metrics looks for the newest whose coverage
  // is complete.
  virtual Result<std::vector<JobRecord>> latest_done(std::size_t limit) const = 0;
  // How many jobs are in each state (without loading their results).
  virtual Result<std::map<JobState, std::int64_t>> counts() const = 0;
};

}  // namespace staracc::store
