// SPDX-License-Identifier: Apache-2.0
#pragma once
// A second satellite for the tests of several missions in one store: the PuJiang-1
// dictionary but for its name, so that only the mission keeps two satellites' samples
// apart.

#include <string>

#include "staracc/mission/dictionary.hpp"

namespace staracc::testing {

// The built-in PuJiang-1 dictionary with "mission" renamed `name`, as its JSON text
// too (the store records the text); throws when the text does not name PuJiang-1.
mission::MissionDictionary pujiang1_renamed(const std::string& name);

}  // namespace staracc::testing
