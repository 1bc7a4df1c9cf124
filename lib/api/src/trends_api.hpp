// SPDX-License-Identifier: Apache-2.0
#pragma once
// /api/v1/trends: one figure of every orbit in a time range, for the console's trend
// plots, Grafana and a report's table: per orbit, or min / max / mean / count per
// bucket of time, in JSON or CSV, with the figure's limit from the alert rules.

#include "query.hpp"

namespace staracc::api {

Response trends(const Query& q, ServiceView& s);

}  // namespace staracc::api
