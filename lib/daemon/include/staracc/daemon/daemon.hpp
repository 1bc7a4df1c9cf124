// SPDX-License-Identifier: Apache-2.0
#pragma once
// The running daemon as the API sees it (api::ServiceView): its config and mission,
// a store connection per thread, the links' registry, the store writer's health, the
// alert rules in use (swapped whole by a reload), the log, systemd's STATUS line and
// /metrics. `staracc serve` makes one and runs the links, the API, the job pool and
// the alert threads around it.

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "staracc/alerts/engine.hpp"
#include "staracc/api/handler.hpp"
#include "staracc/daemon/config.hpp"
#include "staracc/daemon/links.hpp"
#include "staracc/daemon/store_writer.hpp"
#include "staracc/jobs/orbit_jobs.hpp"
#include "staracc/mission/dictionary.hpp"

namespace staracc::daemon {

class Daemon : public api::ServiceView {
 public:
  // `version`: the build's, for staracc_build_info.
  Daemon(ServeConfig config, mission::MissionDictionary mission, alerts::AlertConfig alerts,
         std::string version);

  // api::ServiceView: each thread's own connection to the store (the replica's for
  // reads, where the config names one), and what the daemon knows of itself.
  Result<store::Store*> connection(bool primary) override;
  Result<store::Store*> mission_store(const std::string& mission, bool primary) override;
  const mission::MissionDictionary& mission() const override { return mission_; }
  std::vector<api::LinkStatus> links() const override;
  std::vector<api::LinkCountersAt> link_history(const std::string& name) const override;
  // Failing: the store writer cannot store, a raw archive cannot be written; not
  // ready: the writer is behind by more than its bound.
  api::ServiceHealth health() const override;
  void log_event(const std::string& line) override;
  void log_error(const std::string& line) override;
  bool wants_access_log() const override;
  void log_access(const std::string& line) override;
  std::string metrics_text() const override;
  alerts::AlertConfig alert_rules() const override { return alerts()->config(); }

  // One line for systemd's STATUS (systemctl status): the links by state, the queue
  // and the open alerts.
  std::string status_line() const;
  // A job's outcome, logged and counted (staracc_job_duration_seconds).
  void log_outcome(const jobs::JobOutcome& outcome);
  // Jobs a crash left done but not evaluated are evaluated before any worker runs.
  void evaluate_pending();

  LinkRegistry& registry() { return registry_; }
  void set_writer(const StoreWriter* writer) { writer_ = writer; }
  // The config the daemon started with (a reload changes only its settings.hpp part).
  const ServeConfig& config() const { return config_; }
  // The rules in use; a round of jobs keeps the ones it took to its end.
  std::shared_ptr<const alerts::AlertEngine> alerts() const { return alerts_.load(); }
  void set_alerts(alerts::AlertConfig alerts);

 private:
  const std::string& read_db() const;

  ServeConfig config_;
  mission::MissionDictionary mission_;
  std::string version_;
  std::atomic<std::shared_ptr<const alerts::AlertEngine>> alerts_;  // swapped by a reload
  double started_unix_;                                             // process_start_time_seconds
  mutable LinkRegistry registry_;
  std::atomic<const StoreWriter*> writer_{nullptr};
  std::atomic<double> job_seconds_{0};
  std::atomic<std::uint64_t> jobs_run_{0};
};

}  // namespace staracc::daemon
