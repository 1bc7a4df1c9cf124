// SPDX-License-Identifier: Apache-2.0
#pragma once
// The alerts of the store: their tracks, the alerts and their events, written in one
// transaction per evaluation; the rules and the state machine are in lib/alerts.

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "staracc/core/result.hpp"
#include "staracc/store/alert_records.hpp"
#include "staracc/telemetry/link_counters.hpp"

namespace staracc::store {

// One evaluation's transaction: what it reads is what it writes over, so two workers
// evaluating the same subject never both open its alert. Destroyed uncommitted, it
// rolls back and the evaluation leaves no trace. It is the transaction of the store's
// connection: what the store's other repositories write meanwhile, on the same Store,
// is in it too (a job's outcome, jobs::OrbitJobs).
class AlertEvaluation {
 public:
  virtual ~AlertEvaluation() = default;

  virtual Result<TrackedAlert> read(const AlertKey& key) = 0;
  // Writes the track of `key` (nothing when it is the one read), and for a change its
  // alert, the event and, when it notifies, one outbox row per webhook URL. `before` is
  // what read() returned for the key. The transition, none for kNone.
  virtual Result<std::optional<AlertTransition>> write(const AlertKey& key,
                                                       const TrackedAlert& before,
                                                       const AlertWrite& write) = 0;
  // Marks an orbit's job evaluated, in this transaction.
  virtual Result<void> mark_job_evaluated(std::uint32_t orbit) = 0;
  // The orbit the events written from now on carry (begin_evaluation's at first): a
  // job's evaluation writes its orbit's rules, then the job rule of no orbit.
  virtual void set_orbit(std::optional<std::uint32_t> orbit) = 0;
  virtual Result<void> commit() = 0;
};

class AlertRepository {
 public:
  virtual ~AlertRepository() = default;

  // Starts an evaluation: its events carry `orbit` (none for link and job rules) and
  // its outbox rows are due at `now_unix`.
  virtual Result<std::unique_ptr<AlertEvaluation>> begin_evaluation(
      std::optional<std::uint32_t> orbit, const std::vector<std::string>& webhook_urls,
      double now_unix) = 0;
  // The link alert rules' open window of each link (link::counters_json text).
  virtual Result<void> save_link_window(const std::string& link,
                                        const telemetry::LinkCounters& counters,
                                        double now_unix) = 0;
  virtual Result<std::map<std::string, telemetry::LinkCounters>> link_windows() const = 0;

  virtual Result<std::vector<AlertRecord>> list(const AlertFilter& filter) const = 0;
  virtual Result<std::optional<AlertRecord>> find(std::int64_t id) const = 0;
  virtual Result<std::vector<AlertEvent>> events(std::int64_t alert_id) const = 0;
  virtual Result<std::optional<AlertEvent>> event(std::int64_t event_id) const = 0;
  // Acknowledges an open alert: the alert after it; nothing when there is no such
  // alert; the alert unchanged when it has cleared (there is nothing to acknowledge).
  virtual Result<std::optional<AlertRecord>> ack(std::int64_t id, const std::string& by,
                                                 const std::string& comment) = 0;
  // Shelves an open alert until `until_unix` (unshelves when that is not in the
  // future); as ack() for what it returns.
  virtual Result<std::optional<AlertRecord>> shelve(std::int64_t id, const std::string& by,
                                                    double until_unix, const std::string& comment,
                                                    double now_unix) = 0;
  // Open alerts by severity.
  virtual Result<std::map<Severity, std::int64_t>> open_counts() const = 0;
};

}  // namespace staracc::store
