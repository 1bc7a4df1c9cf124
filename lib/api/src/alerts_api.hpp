// SPDX-License-Identifier: Apache-2.0
#pragma once
// /api/v1/alerts: the list, one alert with its history and deliveries, and the
// operators' acknowledge and shelve (docs/alerts.md); /api/v1/alert-rules: the rules
// in use with their limits.

#include <string>
#include <vector>

#include "query.hpp"

namespace staracc::api {

// GET /api/v1/alerts: the list, filtered and paged, as JSON or CSV.
Response list_alerts(const Query& q, ServiceView& s, const ApiOptions& o);

// GET /api/v1/alerts/{id}: the alert with its history and deliveries; `id` as the path
// has it (a 400 when it is not a whole number above 0).
Response alert_by_id(const std::string& id, const Query& q, ServiceView& s);

// POST /api/v1/alerts/{id}/ack or /shelve (`action`); `who`, the caller's token, names
// who acknowledges or shelves.
Response alert_action(const std::string& id, const std::string& action, const Request& r,
                      ServiceView& s, const std::optional<ApiToken>& who);

// GET /api/v1/alert-rules: every rule, on or off, with its limits by axis.
Response alert_rules(const Query& q, const ServiceView& s);

}  // namespace staracc::api
