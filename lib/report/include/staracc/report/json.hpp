// SPDX-License-Identifier: Apache-2.0
#pragma once
// The result of an interval analysis as JSON: the one shape that `staracc analyze
// --json`, the per-orbit jobs and the API all give (docs/methods.md, "Result shape").
// Angles in arcseconds unless the key says otherwise; a figure that could not be made
// is null, with a "reason" beside it.

#include <initializer_list>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "staracc/analysis/catalogue.hpp"
#include "staracc/analysis/coverage.hpp"
#include "staracc/analysis/interval.hpp"

namespace staracc::report {

nlohmann::json interval_json(const analysis::IntervalResult& result);

// The same, with only the named units (all when `units` is empty).
nlohmann::json interval_json(const analysis::IntervalResult& result,
                             const std::vector<std::string>& units);

// What an orbit's figures were computed from (docs/methods.md, "Coverage"): the
// "coverage" member of a job's result.
nlohmann::json coverage_json(const analysis::IntervalCoverage& coverage);

// The value at `path` ({"coverage", "complete"}) in a result, or null when a step is
// missing; and the finite number there, or nothing.
const nlohmann::json* find_path(const nlohmann::json& j, std::initializer_list<const char*> path);
std::optional<double> number_at(const nlohmann::json& j, std::initializer_list<const char*> path);

// A figure of the catalogue in a stored result, for `unit` and `axis` where it has them:
// the finite number at its place, or nothing. The one reader of figures in stored
// results (the orbit list and its CSV, /metrics, `staracc process`), at the place
// interval_json put them.
std::optional<double> figure_at(const nlohmann::json& result, const analysis::Figure& figure,
                                const std::string& unit = "", const std::string& axis = "");

// The figure's 95 % interval in a stored result, where it has one and it was made: its
// finite lower and upper bounds and effective samples, or nothing.
std::optional<analysis::Bounds> interval_at(const nlohmann::json& result,
                                            const analysis::Figure& figure,
                                            const std::string& unit = "",
                                            const std::string& axis = "");

}  // namespace staracc::report
