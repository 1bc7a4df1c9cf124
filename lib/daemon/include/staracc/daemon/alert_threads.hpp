// SPDX-License-Identifier: Apache-2.0
#pragma once
// The daemon's alert loops (docs/alerts.md): one watches the links — their ingests
// against the CRC and lost-frame rules, their silence while connected — and one per
// webhook URL delivers the outbox, so a slow receiver holds up only its own
// notifications. Each runs on its own thread with its own store connection until
// `stop`.
//
// A reload (SIGHUP) swaps the alert engine whole: each evaluation takes the engine of
// its moment and keeps it to its end, so none sees half of two configs.

#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "staracc/alerts/engine.hpp"
#include "staracc/alerts/webhook.hpp"
#include "staracc/daemon/links.hpp"
#include "staracc/jobs/orbit_jobs.hpp"

namespace staracc::daemon {

// A log line per alert transition: opening and escalating as warnings, clearing as
// information, updates at debug level.
void log_transition(const store::AlertTransition& t);

// The log lines of one job's outcome, wherever it ran (serve's job threads, staracc
// worker): done in how long or failed and why, then its alert transitions.
void log_job_outcome(const jobs::JobOutcome& outcome);

// A connection to the mission's store, trying again with backoff (0.2 s doubling to
// 5 s) until it opens or a stop: a store that is down at the start, or after a restart
// of its server, is waited for, the first failure logged under `who`, and the
// reconnection too. `while_waiting` runs as it waits (a heartbeat). None once stopped.
std::optional<store::Store> open_when_reachable(const std::string& db, const std::string& mission,
                                                const std::string& who,
                                                const std::atomic<bool>& stop,
                                                const std::function<void()>& while_waiting = {});

// The alert engine in use.
using EngineSource = std::function<std::shared_ptr<const alerts::AlertEngine>()>;

// Every link_check_s of the engine in use. `mission` names the daemon's mission in
// the store at `db` (its alerts are that mission's).
void watch_links(const std::string& db, const std::string& mission, const EngineSource& engine,
                 const LinkRegistry& registry, const std::atomic<bool>& stop);

// The outbox of the mission's alerts, to `url`.
void deliver_webhooks(const std::string& db, const std::string& mission,
                      const alerts::DeliveryOptions& options, const std::string& url,
                      const std::atomic<bool>& stop, double period_s = 0.5);

// A delivery thread per webhook URL of a config; started again for a reload that
// changes the URLs or the delivery options. Notifications wait in the store's outbox
// meanwhile, so a restart of the threads loses none.
class WebhookThreads {
 public:
  WebhookThreads(std::string db, std::string mission)
      : db_(std::move(db)), mission_(std::move(mission)) {}
  ~WebhookThreads() { stop(); }
  WebhookThreads(const WebhookThreads&) = delete;
  WebhookThreads& operator=(const WebhookThreads&) = delete;

  // Stops the threads running (each finishes its POST in flight) and starts those of
  // `config`; nothing when `config` delivers as they do.
  void run(const alerts::AlertConfig& config);
  void stop();

 private:
  std::string db_, mission_;
  std::vector<std::string> urls_;
  alerts::DeliveryOptions options_;
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
};

}  // namespace staracc::daemon
