// SPDX-License-Identifier: Apache-2.0
#pragma once
// Alerts as JSON, one shape for the API and the webhooks (docs/alerts.md).

#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "staracc/store/alert_records.hpp"
#include "staracc/store/orbits.hpp"

namespace staracc::alerts {

// The state an operator sees: open, acknowledged, shelved (until shelved_until) or cleared.
store::AlertView view_of(const store::AlertRecord& a, double now_unix);

nlohmann::json alert_json(const store::AlertRecord& a, double now_unix);
nlohmann::json event_json(const store::AlertEvent& e);
nlohmann::json delivery_json(const store::Delivery& d);

// The body of a webhook POST: the event, the alert as it was written with it, the
// on-board time of its orbit (when it has one), the console's pages of the alert and
// the orbit (`console_url` before their paths), and the idempotency key (also sent as
// the Idempotency-Key header).
nlohmann::json notification_json(const store::AlertRecord& a, const store::AlertEvent& e,
                                 const std::string& idempotency_key,
                                 const std::optional<store::OrbitRecord>& orbit = std::nullopt,
                                 const std::string& console_url = "");

}  // namespace staracc::alerts
