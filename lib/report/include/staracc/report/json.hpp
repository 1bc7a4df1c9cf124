#pragma once
// The result of an interval analysis as JSON: the one shape that `staracc analyze
// --json`, the per-orbit jobs and the API all give (docs/methods.md, "Result shape").
// Angles in arcseconds unless the key says otherwise; a figure that could not be made
// is null, with a "reason" beside it.

#include <nlohmann/json_fwd.hpp>

#include "staracc/analysis/interval.hpp"

namespace staracc::report {

nlohmann::json interval_json(const analysis::IntervalResult& result);

// The same, with only the named units (all when `units` is empty).
nlohmann::json interval_json(const analysis::IntervalResult& result,
                             const std::vector<std::string>& units);

}  // namespace staracc::report
