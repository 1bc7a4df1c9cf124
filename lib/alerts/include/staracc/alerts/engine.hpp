// SPDX-License-Identifier: Apache-2.0
#pragma once
// The alert engine: holds the rules and turns each evaluation — an orbit's result, a
// job's outcome, a link's ingest, a link's silence — into steps the store applies
// (docs/alerts.md). Stateless between calls: where each rule stands is in the store,
// so a restart continues every streak. Safe to call from several threads, each with
// its own store connection (each step is one IMMEDIATE transaction).

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "staracc/alerts/evaluate.hpp"
#include "staracc/alerts/rules.hpp"
#include "staracc/core/result.hpp"
#include "staracc/store/store.hpp"
#include "staracc/telemetry/link_counters.hpp"
#include "staracc/telemetry/sample_sink.hpp"

namespace staracc::alerts {

using Transitions = std::vector<store::AlertTransition>;

class AlertEngine {
 public:
  AlertEngine(AlertConfig config, const mission::MissionDictionary& mission);
  const AlertConfig& config() const { return config_; }

  // An orbit's job result against the orbit rules. An orbit that ended more than
  // backfill_age_s before `now_unix` is backfill.
  Result<Transitions> on_orbit(store::AlertRepository& alerts, std::uint32_t orbit,
                               double orbit_end, const analysis::IntervalResult& result,
                               double now_unix) const;
  // A job's outcome against job_failed (subject "jobs"): `failure` is why it failed,
  // empty when it succeeded. The last step of a job's evaluation: it marks the job
  // evaluated in its transaction.
  Result<Transitions> on_job(store::AlertRepository& alerts, std::uint32_t orbit, double orbit_end,
                             const std::string& failure, double now_unix) const;
  // A job's outcome and its alert steps in one transaction of the store's connection:
  // `store_outcome` first stores the job's result or failure in it (on the same Store
  // as `alerts`), then the orbit's rules read `result` (when the job succeeded), the
  // job rule reads `failure`, and the job is marked evaluated. All of it is committed,
  // or none: an error of `store_outcome` or of a step rolls everything back.
  Result<Transitions> on_outcome(store::AlertRepository& alerts, std::uint32_t orbit,
                                 double orbit_end, const analysis::IntervalResult* result,
                                 const std::string& failure, double now_unix,
                                 const std::function<Result<void>()>& store_outcome) const;
  // The counters of one ingest of a link against the link rules.
  Result<Transitions> on_link_ingest(store::AlertRepository& alerts, const std::string& link,
                                     const telemetry::LinkCounters& counters,
                                     double now_unix) const;
  // How long a connected live link has received nothing (0 when it is not connected
  // or receiving).
  Result<Transitions> on_link_silence(store::AlertRepository& alerts, const std::string& link,
                                      double silent_s, double now_unix) const;
  // How long a live link's raw archive has not been writable (0 when it is).
  Result<Transitions> on_link_archive(store::AlertRepository& alerts, const std::string& link,
                                      double failing_s, double now_unix) const;

 private:
  Result<Transitions> observe(store::AlertRepository& alerts,
                              const std::vector<Observation>& observations,
                              std::optional<std::uint32_t> orbit, bool backfill, double now_unix,
                              std::optional<std::uint32_t> evaluated_job = std::nullopt) const;
  // The steps of `observations` written in `tx`, appended to `out`.
  Result<void> observe_in(store::AlertEvaluation& tx, const std::vector<Observation>& observations,
                          std::optional<std::uint32_t> orbit, bool backfill, double now_unix,
                          Transitions& out) const;
  Observation job_observation(std::uint32_t orbit, const std::string& failure) const;
  AlertConfig config_;
  std::string pair_;
  double nominal_angle_deg_;
};

// Splits each link's running counters into ingests: an ingest ends when it holds
// `window_cadus` CADUs, or when the link goes quiet after receiving some. Pure: the
// daemon feeds it the links' totals on each tick.
class LinkIngests {
 public:
  explicit LinkIngests(std::uint64_t window_cadus) : window_(window_cadus) {}
  // The window of the ingests from now on (a reload); open windows keep what they hold.
  void set_window(std::uint64_t window_cadus) { window_ = window_cadus; }
  std::vector<std::pair<std::string, telemetry::LinkCounters>> update(
      const std::vector<std::pair<std::string, telemetry::LinkCounters>>& totals);
  // The open window of a link, to persist it; and one restored at start.
  const telemetry::LinkCounters& pending(const std::string& link) { return links_[link].pending; }
  void restore(const std::string& link, const telemetry::LinkCounters& pending) {
    links_[link].pending = pending;
  }

 private:
  struct Link {
    telemetry::LinkCounters seen, pending;
  };
  std::uint64_t window_;
  std::map<std::string, Link> links_;
};

// One line for the log of a transition: "alert 12 open warning: APS x nea 7.9 arcsec
// above the limit 5 for 2 evaluation(s) (orbit 14)".
std::string transition_line(const store::AlertTransition& t);

}  // namespace staracc::alerts
