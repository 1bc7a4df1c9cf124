// SPDX-License-Identifier: Apache-2.0
#pragma once
// The webhook outbox of the store: one row per event and URL, written in the alert's
// transaction, delivered at least once, in order per URL.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "staracc/core/result.hpp"
#include "staracc/store/alert_records.hpp"

namespace staracc::store {

class Outbox {
 public:
  virtual ~Outbox() = default;

  // The deliveries of one alert's events.
  virtual Result<std::vector<Delivery>> of_alert(std::int64_t alert_id) const = 0;
  // The next delivery of each URL (or of `url` only) that is due: one at a time per
  // URL, oldest first, so a receiver sees the events of an alert in order.
  virtual Result<std::vector<Delivery>> due(double now_unix, const std::string& url) const = 0;
  virtual Result<void> succeeded(std::int64_t id) = 0;
  virtual Result<void> failed(std::int64_t id, const std::string& error,
                              double next_attempt_unix) = 0;
  // Pending deliveries created before `created_before_unix` are given up as expired.
  virtual Result<std::size_t> expire(double created_before_unix) = 0;
  // Deliveries by state.
  virtual Result<std::map<DeliveryState, std::int64_t>> counts() const = 0;
};

}  // namespace staracc::store
