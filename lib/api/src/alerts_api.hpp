#pragma once
// /api/v1/alerts: the list, one alert with its history and deliveries, and the
// operators' acknowledge and shelve (docs/alerts.md).

#include <string>
#include <vector>

#include "query.hpp"

namespace staracc::api {

// parts: the path split at '/', starting "api", "v1", "alerts".
// `who`: the caller's token, which names who acknowledges or shelves.
Response alerts_endpoint(const std::vector<std::string>& parts, const Request& r, const Query& q,
                         ServiceView& s, const ApiOptions& o, const std::optional<ApiToken>& who);

}  // namespace staracc::api
