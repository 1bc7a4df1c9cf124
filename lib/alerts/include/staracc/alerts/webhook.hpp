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

struct PostResult {
  bool ok = false;
  int status = 0;     // the HTTP status, 0 when none came
  std::string error;  // why it failed
};

// POSTs `body` (application/json) with an Idempotency-Key header; connect, send and
// answer within `timeout_s`.
PostResult post_json(const std::string& url, const std::string& body, const std::string& idempotency_key,
                     double timeout_s);

struct DeliveryOutcome {
  store::Delivery delivery;  // as it was before this attempt
  bool ok = false;
  std::string error;
  double next_attempt_at = 0;  // when it failed
};

// When the n-th failed attempt (from 1) is retried: base × 2^(n-1), at most max.
double retry_delay_s(const DeliveryOptions& options, int failed_attempts);

// Expires what waited too long, then sends each due notification (of `url` only, when
// given) once.
std::vector<DeliveryOutcome> deliver_due(store::Store& store, const DeliveryOptions& options, double now_unix,
                                         const std::string& url = "");

}  // namespace staracc::alerts
