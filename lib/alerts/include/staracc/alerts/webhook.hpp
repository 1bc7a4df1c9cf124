// SPDX-License-Identifier: Apache-2.0
#pragma once
// Webhook delivery from the store's outbox (docs/alerts.md, "Delivery"): each pending
// notification is POSTed as JSON with its idempotency key; a 2xx answer delivers it,
// anything else retries it later with exponential backoff. Notifications of one URL go
// one at a time, in order. Only plain http:// (put TLS in a relay).

#include <string>
#include <vector>

#include "staracc/alerts/rules.hpp"
#include "staracc/store/store.hpp"

namespace staracc::alerts {

// POSTs `body` (application/json) with an Idempotency-Key header; connect, send and
// answer within `timeout_s`.
// Returns the HTTP status (2xx), or why it failed (another status is a failure).
Result<int> post_json(const std::string& url, const std::string& body,
                      const std::string& idempotency_key, double timeout_s);

struct DeliveryOutcome {
  store::Delivery delivery;    // as it was before this attempt
  Result<void> result;         // delivered, or why not
  double next_attempt_at = 0;  // when it failed
};

// When the n-th failed attempt (from 1) is retried: base × 2^(n-1), at most max.
double retry_delay_s(const DeliveryOptions& options, int failed_attempts);

// Expires what waited too long, then sends each due notification (of `url` only, when
// given) once.
// An error is the store's (each delivery's own failure is in its outcome).
Result<std::vector<DeliveryOutcome>> deliver_due(store::Store& store,
                                                 const DeliveryOptions& options, double now_unix,
                                                 const std::string& url = "");

}  // namespace staracc::alerts
