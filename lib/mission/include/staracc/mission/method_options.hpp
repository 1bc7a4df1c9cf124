// SPDX-License-Identifier: Apache-2.0
#pragma once
// What a mission dictionary implies for the accuracy methods: the sample periods, the
// nominal inter-boresight angle and the sky rate (METHODS §2–4). The per-orbit jobs,
// `staracc analyze --db` and the API's interval analyses all take their options from
// here, so the same data gives the same figures whichever way it is analysed.

#include "staracc/analysis/interval.hpp"
#include "staracc/mission/dictionary.hpp"

namespace staracc::mission {

analysis::MethodOptions method_options(const MissionDictionary& mission);

}  // namespace staracc::mission
