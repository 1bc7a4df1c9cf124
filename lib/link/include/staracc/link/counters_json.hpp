// SPDX-License-Identifier: Apache-2.0
#pragma once
// Link counters as JSON, for the ingest summary, the store and the API.

#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "staracc/link/decoder.hpp"

namespace staracc::link {

nlohmann::json counters_json(const LinkCounters& c);
// What a scalar counter counts, in a sentence (the HELP of its metric); empty for a
// name that is no counter.
std::string_view counter_help(std::string_view name);
// Every scalar counter by its name (counters_json's keys), in one fixed order.
std::vector<std::pair<std::string_view, std::uint64_t>> scalar_counters(const LinkCounters& c);
// The counters of counters_json's text (missing or malformed members are zero).
LinkCounters counters_from_json(const nlohmann::json& j);

// The samples a stream's decoder refused as implausible in time, in words ("3498 dated
// before the mission's launch (2015-09-25T00:00:00.000Z), 12 dated more than 86400 s
// after this computer's clock"); nothing when it refused none.
std::optional<std::string> implausible_samples(const LinkCounters& c,
                                               const mission::MissionDictionary& mission);

// Why a stream that yielded no sample yielded none, from its counters, with what to
// check ("not a CADU stream: ...", "every frame is of spacecraft ..."); nothing when
// it yielded samples.
std::optional<std::string> why_no_samples(const LinkCounters& c,
                                          const mission::MissionDictionary& mission);

}  // namespace staracc::link
