// SPDX-License-Identifier: Apache-2.0
#pragma once
// The per-orbit accuracy jobs: find the orbits in the stored dual-unit samples
// (METHODS §5), queue the job of each orbit once it is complete and its data has
// settled, and again when late data arrives, and run them. Jobs live in the store, so
// they survive a restart. The daemon calls this in a loop; `staracc process` once.

#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>

#include "staracc/alerts/engine.hpp"
#include "staracc/analysis/interval.hpp"
#include "staracc/core/result.hpp"
#include "staracc/mission/dictionary.hpp"
#include "staracc/store/store.hpp"

namespace staracc::jobs {

struct JobOptions {
  double settle_s = 300;         // an orbit's data unchanged this long before its job runs
  double partial_above_deg = 5;  // an orbit starting above this argument of latitude is partial
};

// How the store finds the mission's orbits (METHODS §5): from its dual-unit samples, or,
// for a mission without them, from constants.orbit_period_s and constants.node_time.
store::OrbitRules orbit_rules(const mission::MissionDictionary& mission, double partial_above_deg);

struct JobOutcome {
  store::OrbitId orbit_id = 0;
  std::string orbit_label;  // store::orbit_label's, for the log
  Result<void> result;      // done, or why the job failed
  double duration_s = 0;
  alerts::Transitions alerts;  // what the outcome did to the alerts
  Result<void> alerts_result;  // evaluated, or why the alerts could not be
};

// The samples of [from, to) of the store's mission, ready for analysis::analyze_interval:
// the pair named as the mission's dictionary names it. `into` keeps its capacity (a job
// worker reads orbit after orbit into one). The one way an interval leaves the store
// for the methods: the jobs, the API's series and analyses, `staracc analyze`.
Result<void> load_stored_interval(store::Store& store, const mission::MissionDictionary& mission,
                                  std::optional<double> from, std::optional<double> to,
                                  analysis::IntervalInput& into);

// Every method on [from, to) of the store, with the mission's method options: an orbit
// job's figures for an interval of the caller's choosing.
Result<analysis::IntervalResult> analyse_stored(store::Store& store,
                                                const mission::MissionDictionary& mission,
                                                double from, double to,
                                                std::size_t unit_threads = 1);

// The threads each of `workers` job workers may analyse its units on: the machine's
// cores shared out among them, at least one.
std::size_t unit_threads_per_worker(std::size_t workers);

// One thread uses an OrbitJobs at a time: each job worker has its own, over its own
// store connection (it keeps the last orbit's samples to load the next into).
class OrbitJobs {
 public:
  // With `alerts`, each outcome is evaluated against the alert rules.
  OrbitJobs(store::Store& store, const mission::MissionDictionary& mission, JobOptions options = {},
            const alerts::AlertEngine* alerts = nullptr);

  // The alert rules of the jobs from now on (a reload); nullptr: none.
  void use_alerts(const alerts::AlertEngine* alerts) { alerts_ = alerts; }
  // The threads one job's units are analysed on (analysis::analyze_interval; default
  // 1): more where the machine has cores no other job worker uses.
  void analyse_units_on(std::size_t threads) { unit_threads_ = threads; }
  // How long a claimed job stays this process's without a renewal (LeaseKeeper's).
  void lease_for(double seconds) { lease_s_ = seconds; }

  // Jobs left running by a process that died are queued again; call once at start.
  Result<std::size_t> recover();
  // Refreshes the orbits and queues the jobs that are due; returns how many were queued.
  Result<std::size_t> schedule(double now_unix);
  // Runs the oldest queued job; nothing when none is queued; an error when the queue
  // cannot be read (a job's own failure is in its outcome).
  Result<std::optional<JobOutcome>> run_next();
  // Evaluates the alert rules on every job a crash left done or failed but not
  // evaluated, in orbit order; call once at start, before the workers run.
  Result<std::vector<JobOutcome>> evaluate_pending();

 private:
  // The analysis of an orbit's stored samples with the mission's options.
  Result<analysis::IntervalResult> analyse(const store::OrbitRecord& orbit) const;
  // What the last analysed orbit's figures were computed from (its result's "coverage"):
  // with "alerts" when its figures wait for the rest of it before the alert rules judge
  // them (partial, and no orbit after it has arrived).
  nlohmann::json coverage_of(const store::OrbitRecord& orbit) const;
  // Where the orbit's end came from, in words (its coverage's "end"), given the first
  // orbit starting at or after that end, if any.
  std::string end_source(const store::OrbitRecord& orbit,
                         const std::optional<store::OrbitRecord>& next) const;

  store::Store& store_;
  const mission::MissionDictionary& mission_;
  JobOptions options_;
  analysis::MethodOptions methods_;
  store::OrbitRules orbit_rules_;
  const alerts::AlertEngine* alerts_;
  std::size_t unit_threads_ = 1;
  double lease_s_ = store::kDefaultLeaseS;
  // The last orbit's samples: the next orbit's are loaded into the same vectors, so a
  // long run of jobs does not allocate and fault in fresh memory for each.
  mutable analysis::IntervalInput samples_;
};

}  // namespace staracc::jobs
