#pragma once
// Link counters as JSON, for the ingest summary, the store and the API.

#include <nlohmann/json_fwd.hpp>

#include "staracc/link/decoder.hpp"

namespace staracc::link {

nlohmann::json counters_json(const LinkCounters& c);
// The inverse, for counters stored as JSON; unknown keys are ignored.
LinkCounters counters_from_json(const nlohmann::json& j);

}  // namespace staracc::link
