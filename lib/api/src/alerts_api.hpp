// SPDX-License-Identifier: Apache-2.0
#pragma once
// /api/v1/alerts: the list, one alert with its history and deliveries, and the
// operators' acknowledge and shelve (docs/alerts.md); /api/v1/alert-rules: the rules
// in use with their limits.

#include <string>
#include <vector>

#include "query.hpp"

namespace staracc::api {

// parts: the path split at '/', starting "api", "v1", "alerts".
// `who`: the caller's token, which names who acknowledges or shelves.
Response alerts_endpoint(const std::vector<std::string>& parts, const Request& r, const Query& q,
                         ServiceView& s, const ApiOptions& o, const std::optional<ApiToken>& who);

// GET /api/v1/alert-rules: every rule, on or off, with its limits by axis.
Response alert_rules(const Query& q, const ServiceView& s);

}  // namespace staracc::api
