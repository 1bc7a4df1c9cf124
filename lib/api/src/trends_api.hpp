// SPDX-License-Identifier: Apache-2.0
#pragma once
// /api/v1/trends: one figure of every orbit in a time range, for the console's trend
// plots, Grafana and a report's table: per orbit, or min / max / mean / count per
// bucket of time, in JSON or CSV, with the figure's limit from the alert rules; and
// /api/v1/figures, the figures there are (the catalogue, analysis/catalogue.hpp).

#include <nlohmann/json_fwd.hpp>

#include "query.hpp"
#include "staracc/alerts/rules.hpp"
#include "staracc/analysis/catalogue.hpp"

namespace staracc::api {

Response trends(const Query& q, ServiceView& s);

// The limit of `rule` in use (the mission dictionary's specification, or the config's
// override): by axis for a per-axis rule, else one number; null where the rule is off
// or absent (the console then colours nothing).
nlohmann::json rule_limit(const alerts::AlertConfig& rules, const std::string& rule, bool per_axis);
// The limit of the rule that holds a figure; null for a figure no rule holds.
nlohmann::json figure_limit(const alerts::AlertConfig& rules, const analysis::Figure& figure);

// Every figure of a result: its name, title, what it is of, axes, unit, place in a
// result, /metrics gauge, key in the orbit list, and the alert rule that holds it with
// that rule's state and limit in this daemon's config.
Response list_figures(const Query& q, const ServiceView& s);

}  // namespace staracc::api
