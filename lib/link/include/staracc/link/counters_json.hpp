#pragma once
// Link counters as JSON, for the ingest summary, the store and the API.

#include <nlohmann/json_fwd.hpp>

#include "staracc/link/decoder.hpp"

namespace staracc::link {

nlohmann::json counters_json(const LinkCounters& c);

}  // namespace staracc::link
