// SPDX-License-Identifier: Apache-2.0
#include "staracc/daemon/alert_threads.hpp"

#include <algorithm>
#include <chrono>
#include <optional>
#include <thread>

#include "staracc/core/time.hpp"
#include "staracc/daemon/log.hpp"

namespace staracc::daemon {
namespace {

// Sleeps `seconds` in short steps, so that a stop is seen at once; `each_step`, when
// given, runs at every step (a heartbeat).
void pause(double seconds, const std::atomic<bool>& stop,
           const std::function<void()>& each_step = {}) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!stop && std::chrono::steady_clock::now() < until) {
    if (each_step) each_step();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

void log_all(const Result<alerts::Transitions>& r, const std::string& what) {
  if (!r) {
    log(Level::kError, "alerts: " + what + ": " + r.error());
    return;
  }
  for (const auto& t : r.value()) log_transition(t);
}

}  // namespace

std::optional<store::Store> open_when_reachable(const std::string& db, const std::string& mission,
                                                const std::string& who,
                                                const std::atomic<bool>& stop,
                                                const std::function<void()>& while_waiting) {
  double backoff_s = 0;
  while (!stop) {
    auto s = store::Store::open(db, mission, store::MissionUse::kExisting);
    if (s) {
      if (backoff_s > 0) log(Level::kInfo, who + ": connected to the store again");
      return std::move(s).value();
    }
    if (backoff_s == 0) log(Level::kError, who + ": " + s.error() + "; trying again");
    backoff_s = std::clamp(backoff_s * 2, 0.2, 5.0);
    pause(backoff_s, stop, while_waiting);
  }
  return std::nullopt;
}

void log_transition(const store::AlertTransition& t) {
  using Kind = store::AlertEventKind;
  const Kind kind = t.event.kind;
  const Level level = kind == Kind::kOpen || kind == Kind::kEscalate ? Level::kWarning
                      : kind == Kind::kUpdate                        ? Level::kDebug
                                                                     : Level::kInfo;
  log(level, alerts::transition_line(t));
}

void log_job_outcome(const jobs::JobOutcome& outcome) {
  const std::string& orbit = outcome.orbit_label;
  if (outcome.result) {
    log(Level::kInfo, "jobs: " + orbit + " done in " +
                          std::to_string(static_cast<int>(outcome.duration_s * 1000)) + " ms");
  } else {
    log(Level::kError, "jobs: " + orbit + " failed: " + outcome.result.error());
  }
  for (const auto& t : outcome.alerts) log_transition(t);
  if (!outcome.alerts_result)
    log(Level::kError, "alerts: " + orbit + ": " + outcome.alerts_result.error());
}

namespace {
void watch_links_on(store::AlertRepository& store, const store::Store& connection,
                    const EngineSource& engine, const LinkRegistry& registry,
                    alerts::LinkIngests& ingests, const std::atomic<bool>& stop);
}  // namespace

void watch_links(const std::string& db, const std::string& mission, const EngineSource& engine,
                 const LinkRegistry& registry, const std::atomic<bool>& stop) {
  alerts::LinkIngests ingests(engine()->config().link_window_cadus);
  bool restored = false;
  while (!stop) {
    auto s = open_when_reachable(db, mission, "alerts", stop);
    if (!s) return;
    store::AlertRepository& store = s->alerts();
    // Each link's open window is in the store, so a restart goes on with it.
    if (!restored) {
      if (auto saved = store.link_windows(); saved) {
        for (const auto& [name, counters] : saved.value()) ingests.restore(name, counters);
        restored = true;
      } else {
        log(Level::kError, "alerts: cannot read the link windows: " + saved.error());
      }
    }
    watch_links_on(store, *s, engine, registry, ingests, stop);
  }
}

namespace {

// The link rules on one store connection, until a stop or until it is lost.
void watch_links_on(store::AlertRepository& store, const store::Store& connection,
                    const EngineSource& engine, const LinkRegistry& registry,
                    alerts::LinkIngests& ingests, const std::atomic<bool>& stop) {
  while (!stop && !connection.connection_lost()) {
    pause(engine()->config().link_check_s, stop);
    if (stop) break;
    const std::shared_ptr<const alerts::AlertEngine> rules = engine();
    ingests.set_window(rules->config().link_window_cadus);
    const double now = unix_now();
    std::vector<std::pair<std::string, telemetry::LinkCounters>> totals;
    const auto entries = registry.entries();
    totals.reserve(entries.size());
    for (const LinkRegistry::Entry& e : entries) totals.emplace_back(e.name, e.counters);
    for (const auto& [name, counters] : ingests.update(totals)) {
      log_all(rules->on_link_ingest(store, name, counters, now), name);
    }
    for (const auto& [name, counters] : totals) {
      if (auto r = store.save_link_window(name, ingests.pending(name), now); !r)
        log(Level::kError, "alerts: " + name + ": " + r.error());
    }
    // A live link should be receiving while a station is connected to it.
    for (const LinkRegistry::Entry& e : entries) {
      const double silent =
          e.state == api::LinkState::kConnected ? now - std::max(e.last_data, e.state_since) : 0.0;
      log_all(rules->on_link_silence(store, e.name, silent, now), e.name);
      // A live link whose raw archive cannot be written reads nothing: critical.
      if (e.kind != api::LinkKind::kDropDir && e.kind != api::LinkKind::kRawArchive) {
        const double failing = e.archive_failing_since > 0 ? now - e.archive_failing_since : 0.0;
        log_all(rules->on_link_archive(store, e.name, failing, now), e.name);
      }
    }
  }
}

}  // namespace

void deliver_webhooks(const std::string& db, const std::string& mission,
                      const alerts::DeliveryOptions& options, const std::string& url,
                      const std::atomic<bool>& stop, double period_s) {
  std::optional<store::Store> s;
  while (!stop) {
    if (!s || s->connection_lost()) {
      s = open_when_reachable(db, mission, "webhooks", stop);
      if (!s) return;
    }
    bool delivered = false;
    const auto outcomes = alerts::deliver_due(*s, options, unix_now(), url);
    if (!outcomes) log(Level::kError, "webhooks: " + url + ": " + outcomes.error());
    for (const alerts::DeliveryOutcome& o :
         outcomes ? outcomes.value() : std::vector<alerts::DeliveryOutcome>{}) {
      delivered = delivered || o.result.ok();
      const store::Delivery& d = o.delivery;
      const std::string what = "webhook " + d.url + " " +
                               std::string(store::event_kind_name(d.event_kind)) + " of alert " +
                               std::to_string(d.alert_id) + " (" + d.idempotency_key + ")";
      if (o.result) {
        log(Level::kInfo,
            what + " delivered" +
                (d.attempts > 0 ? " after " + std::to_string(d.attempts + 1) + " attempts" : ""));
      } else {
        log(Level::kWarning, what + " failed: " + o.result.error() + "; retry at " +
                                 format_iso8601(o.next_attempt_at));
      }
    }
    // After a delivery the URL's next notification is due at once.
    if (!delivered) pause(period_s, stop);
  }
}

void WebhookThreads::run(const alerts::AlertConfig& config) {
  if (!threads_.empty() && config.webhooks == urls_ && config.delivery == options_) return;
  stop();
  urls_ = config.webhooks;
  options_ = config.delivery;
  stop_ = false;
  // Each thread reads the vectors' own copies, which live until the threads are joined.
  for (const std::string& url : urls_) {
    threads_.emplace_back([this, &url] { deliver_webhooks(db_, mission_, options_, url, stop_); });
  }
}

void WebhookThreads::stop() {
  stop_ = true;
  for (std::thread& t : threads_) t.join();
  threads_.clear();
}

}  // namespace staracc::daemon
