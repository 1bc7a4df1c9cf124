// SPDX-License-Identifier: Apache-2.0
#pragma once
// An orbit as a request names it (docs/store.md, "Orbit identity"): "@17", the store's
// id, which always names one orbit; or "5", the on-board number, where only one orbit
// has it. Internal to the API.

#include <nlohmann/json.hpp>
#include <string>

#include "staracc/store/orbits.hpp"

namespace staracc::api {

class ServiceView;

// The orbit `ref` names. Throws BadParameter (400) for a ref of neither form, and
// EarlyAnswer with a 404 when no orbit is named, or a 409 listing the candidates (id,
// number, start, end, and the path that names each) when several orbits have the number.
store::OrbitRecord find_orbit(const std::string& ref, ServiceView& s, const std::string& what);

// The path segment that names an orbit whatever the store holds: "@17".
std::string orbit_ref(const store::OrbitRecord& orbit);

// id, number, start, end, partial, complete: an orbit in a list or an answer.
nlohmann::json orbit_json(const store::OrbitRecord& o);

}  // namespace staracc::api
