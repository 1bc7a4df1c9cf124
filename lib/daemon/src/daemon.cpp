// SPDX-License-Identifier: Apache-2.0
#include "staracc/daemon/daemon.hpp"

#include <map>

#include "staracc/api/prometheus.hpp"
#include "staracc/core/time.hpp"
#include "staracc/daemon/alert_threads.hpp"
#include "staracc/daemon/log.hpp"
#include "staracc/daemon/metrics.hpp"
#include "staracc/store/jobs.hpp"

namespace staracc::daemon {
namespace {

// The calling thread's store connection to one mission: SQLite connections are not
// shared across threads, and WAL lets these read while the links write. The daemon
// made its own mission at start (prepare_store), so this only finds missions.
Result<store::Store*> thread_store(const std::string& db, const std::string& mission) {
  // One per store location and mission (the API's threads hold the primary's and the
  // replica's, and those of the missions requests name).
  thread_local std::map<std::pair<std::string, std::string>, store::Store> connections;
  auto it = connections.find({db, mission});
  if (it != connections.end() && it->second.connection_lost()) {
    // The server went away (a PostgreSQL restart): this request opens a new one.
    connections.erase(it);
    it = connections.end();
  }
  if (it == connections.end()) {
    auto s = store::Store::open(db, mission, store::MissionUse::kExisting);
    if (!s) return s.failure();
    it = connections.emplace(std::pair{db, mission}, std::move(s).value()).first;
  }
  return &it->second;
}

// One gauge family by a label; a store that cannot be read leaves the family out (a
// series that is absent, not a false zero) and says so in the log.
template <class Enum>
void gauges(api::Exposition& out, const char* name, const char* help, const char* label,
            std::initializer_list<Enum> values, std::string_view (*name_of)(Enum),
            const Result<std::map<Enum, std::int64_t>>& counts) {
  if (!counts) {
    log(Level::kError, std::string("metrics: ") + name + ": " + counts.error());
    return;
  }
  out.family(name, "gauge", help);
  for (const Enum v : values) {
    const auto it = counts.value().find(v);
    out.sample(name, {{label, name_of(v)}},
               static_cast<double>(it == counts.value().end() ? 0 : it->second));
  }
}

// The families read from the store: jobs, open alerts, deliveries, the orbit
// counter's events and the figures of the newest orbit with a complete result.
void write_store_metrics(api::Exposition& out, store::Store& st) {
  using store::JobState;
  gauges(out, "staracc_jobs", "Per-orbit jobs by state.", "state",
         {JobState::kQueued, JobState::kRunning, JobState::kDone, JobState::kFailed},
         store::job_state_name, st.jobs().counts());
  gauges(out, "staracc_alerts_open", "Open alerts (acknowledged and shelved included) by severity.",
         "severity", {store::Severity::kWarning, store::Severity::kCritical}, store::severity_name,
         st.alerts().open_counts());
  gauges(out, "staracc_alert_deliveries", "Webhook notifications by state.", "state",
         {store::DeliveryState::kPending, store::DeliveryState::kDelivered,
          store::DeliveryState::kExpired},
         store::delivery_state_name, st.outbox().counts());
  if (auto events = st.orbits().counter_events()) {
    std::map<store::CounterEventKind, double> by_kind;
    for (const store::CounterEvent& e : events.value()) ++by_kind[e.kind];
    out.family("staracc_orbit_numbering_events_total", "counter",
               "Orbits where the on-board orbit counter did not count on (docs/store.md): "
               "back (a reset), repeat (a number seen at another time), jump.");
    for (const auto kind : {store::CounterEventKind::kBack, store::CounterEventKind::kRepeat,
                            store::CounterEventKind::kJump}) {
      out.sample("staracc_orbit_numbering_events_total",
                 {{"kind", store::counter_event_name(kind)}}, by_kind[kind]);
    }
  } else {
    log(Level::kError, "metrics: the orbit counter's events: " + events.error());
  }
  if (auto latest = st.jobs().latest_done(kCoveredOrbitLookback)) {
    const std::optional<store::JobRecord> job = newest_covered(latest.value());
    std::optional<store::OrbitRecord> orbit;
    if (job) {
      if (auto o = st.orbits().find(job->orbit_id)) orbit = o.value();
    }
    write_orbit_figures(out, job, orbit);
  } else {
    log(Level::kError, "metrics: the latest orbit's figures: " + latest.error());
  }
}

}  // namespace

Daemon::Daemon(ServeConfig config, mission::MissionDictionary mission, alerts::AlertConfig alerts,
               std::string version)
    : config_(std::move(config)),
      mission_(std::move(mission)),
      version_(std::move(version)),
      alerts_(std::make_shared<const alerts::AlertEngine>(std::move(alerts), mission_)),
      started_unix_(unix_now()) {}

const std::string& Daemon::read_db() const {
  return config_.read_db.empty() ? config_.db : config_.read_db;
}

Result<store::Store*> Daemon::connection(bool primary) {
  return thread_store(primary ? config_.db : read_db(), mission_.mission);
}

Result<store::Store*> Daemon::mission_store(const std::string& mission, bool primary) {
  return thread_store(primary ? config_.db : read_db(), mission);
}

std::vector<api::LinkStatus> Daemon::links() const { return registry_.snapshot(); }

std::vector<api::LinkCountersAt> Daemon::link_history(const std::string& name) const {
  return registry_.history(name, unix_now());
}

api::ServiceHealth Daemon::health() const {
  api::ServiceHealth h;
  if (const StoreWriter* w = writer_.load()) {
    if (std::string p = w->problem(); !p.empty()) h.failing.push_back(std::move(p));
    if (w->backlog_samples() > kMaxBacklogSamples) {
      h.not_ready.push_back("the store writer is behind: " + std::to_string(w->backlog_samples()) +
                            " sample(s) wait, over the bound of " +
                            std::to_string(kMaxBacklogSamples) + " (TCP stations are paused)");
    }
  }
  for (std::string& p : registry_.archive_problems()) h.failing.push_back(std::move(p));
  return h;
}

void Daemon::log_event(const std::string& line) { log(Level::kInfo, line); }
void Daemon::log_error(const std::string& line) { log(Level::kError, line); }
bool Daemon::wants_access_log() const { return log_threshold() == Level::kDebug; }
void Daemon::log_access(const std::string& line) { log(Level::kDebug, line); }

std::string Daemon::status_line() const {
  std::map<std::string, int> by_state;
  for (const api::LinkStatus& l : registry_.snapshot()) {
    if (l.state != api::LinkState::kDone) ++by_state[std::string(api::link_state_name(l.state))];
  }
  std::string links;
  for (const auto& [state, n] : by_state) {
    if (!links.empty()) links += ", ";
    links += std::to_string(n) + " " + state;
  }
  std::string line = "links: " + (links.empty() ? std::string("none") : links);
  const auto connected = thread_store(config_.db, mission_.mission);
  if (!connected) return line + "; the store cannot be opened";
  store::Store& st = *connected.value();
  if (auto jobs = st.jobs().counts()) {
    const auto q = jobs.value().find(store::JobState::kQueued);
    line += "; jobs queued: " + std::to_string(q == jobs.value().end() ? 0 : q->second);
  }
  if (auto open = st.alerts().open_counts()) {
    std::int64_t n = 0;
    for (const auto& [severity, count] : open.value()) n += count;
    line += "; alerts open: " + std::to_string(n);
  }
  return line;
}

std::string Daemon::metrics_text() const {
  api::Exposition out;
  write_build_info(out, version_, mission_);
  write_process_metrics(out, started_unix_);
  registry_.write_metrics(out);
  out.family("staracc_job_duration_seconds", "summary", "Time spent running orbit jobs.")
      .sample("staracc_job_duration_seconds_sum", job_seconds_.load())
      .sample("staracc_job_duration_seconds_count", static_cast<double>(jobs_run_.load()));
  if (const StoreWriter* w = writer_.load()) {
    out.family("staracc_store_backlog_samples", "gauge",
               "Decoded samples waiting for the store writer.")
        .sample("staracc_store_backlog_samples", static_cast<double>(w->backlog_samples()));
    out.family("staracc_store_write_failures_total", "counter",
               "Store writes that failed and were retried.")
        .sample("staracc_store_write_failures_total", static_cast<double>(w->write_failures()));
    out.family("staracc_store_writable", "gauge",
               "1 while the store writer stores, 0 while the store cannot be written.")
        .sample("staracc_store_writable", w->problem().empty() ? 1 : 0);
  }
  const api::ServiceHealth h = health();
  out.family("staracc_health_failing", "gauge",
             "What keeps the daemon from making progress (/healthz answers 503 above 0).")
      .sample("staracc_health_failing", static_cast<double>(h.failing.size()));
  out.family("staracc_health_not_ready", "gauge",
             "What keeps it from taking more work, beyond the failing (/readyz).")
      .sample("staracc_health_not_ready", static_cast<double>(h.not_ready.size()));
  // Without the store its families are left out (absent series, not false zeros).
  if (const auto connected = thread_store(config_.db, mission_.mission)) {
    write_store_metrics(out, *connected.value());
  } else {
    log(Level::kError, "metrics: " + connected.error());
  }
  return out.text();
}

void Daemon::log_outcome(const jobs::JobOutcome& outcome) {
  job_seconds_ = job_seconds_.load() + outcome.duration_s;
  ++jobs_run_;
  log_job_outcome(outcome);
}

void Daemon::evaluate_pending() {
  auto s = store::Store::open(config_.db, mission_);
  if (!s) return;
  const std::shared_ptr<const alerts::AlertEngine> rules = alerts();
  jobs::OrbitJobs jobs(s.value(), mission_, {config_.settle_s, 5.0}, rules.get());
  const auto evaluated = jobs.evaluate_pending();
  if (!evaluated) {
    log(Level::kError, "alerts: " + evaluated.error());
    return;
  }
  for (const auto& o : evaluated.value()) {
    if (!o.alerts_result) {
      log(Level::kError, "alerts: " + o.orbit_label + ": " + o.alerts_result.error());
      continue;
    }
    log(Level::kInfo, "alerts: " + o.orbit_label + " evaluated after a restart");
    for (const auto& t : o.alerts) log_transition(t);
  }
}

void Daemon::set_alerts(alerts::AlertConfig alerts) {
  alerts_.store(std::make_shared<const alerts::AlertEngine>(std::move(alerts), mission_));
}

}  // namespace staracc::daemon
