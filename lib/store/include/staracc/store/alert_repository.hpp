#pragma once
// The alerts of the store: their tracks, the alerts and their events, applied in one
// transaction per evaluation; the rules and the state machine are in lib/alerts.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "staracc/core/result.hpp"
#include "staracc/store/alert_records.hpp"

namespace staracc::store {

class AlertRepository {
 public:
  virtual ~AlertRepository() = default;

  // For each request, reads the track and the open alert of its key, asks its
  // decision what to do, and writes the track, the alert, its event and (when the step
  // notifies) one outbox row per URL; all requests in one transaction, so an
  // evaluation is stored whole or not at all. Returns the transitions (none for kNone).
  // With `evaluated_job`, that orbit's job is marked evaluated in the same transaction.
  virtual Result<std::vector<AlertTransition>> step(const std::vector<AlertRequest>& requests,
                                                    std::optional<std::uint32_t> orbit,
                                                    const std::vector<std::string>& webhook_urls,
                                                    double now_unix,
                                                    std::optional<std::uint32_t> evaluated_job) = 0;
  // The link alert rules' open window of each link (link::counters_json text).
  virtual Result<void> save_link_window(const std::string& link, const std::string& counters_json,
                                        double now_unix) = 0;
  virtual Result<std::map<std::string, std::string>> link_windows() const = 0;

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
  virtual Result<std::map<std::string, std::int64_t>> open_counts() const = 0;
};

}  // namespace staracc::store
