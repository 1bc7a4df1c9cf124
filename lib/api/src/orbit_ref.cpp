// SPDX-License-Identifier: Apache-2.0
#include "orbit_ref.hpp"

#include <charconv>

#include "query.hpp"
#include "staracc/api/handler.hpp"

namespace staracc::api {
namespace {

std::optional<std::uint32_t> whole_number(std::string_view s) {
  std::uint32_t v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc{} || p != s.data() + s.size()) return std::nullopt;
  return v;
}

}  // namespace

std::string orbit_ref(const store::OrbitRecord& orbit) { return "@" + std::to_string(orbit.id); }

nlohmann::json orbit_json(const store::OrbitRecord& o) {
  using nlohmann::json;
  return {{"id", o.id},
          {"number", o.number},
          {"start", format_iso8601(o.start)},
          {"end", o.end ? json(format_iso8601(*o.end)) : json(nullptr)},
          {"partial", o.partial},
          {"closed", o.complete}};  // its end known: its job may run
}

store::OrbitRecord find_orbit(const std::string& ref, ServiceView& s, const std::string& what) {
  const bool by_id = !ref.empty() && ref[0] == '@';
  const auto n = whole_number(by_id ? std::string_view(ref).substr(1) : std::string_view(ref));
  if (!n) {
    throw BadParameter{what, "'" + ref + "' is neither an orbit number (5) nor an orbit id (@17)"};
  }
  if (by_id) {
    const auto orbit = from_store(read_store(s).orbits().find(*n), "orbit");
    if (!orbit) throw EarlyAnswer{error(404, "not_found", "no orbit of id " + ref)};
    return *orbit;
  }
  auto orbits = from_store(read_store(s).orbits().numbered(*n), "orbits of a number");
  if (orbits.empty()) throw EarlyAnswer{error(404, "not_found", "no orbit " + ref)};
  if (orbits.size() == 1) return orbits.front();
  // The counter repeated (an on-board reset, an older archive): the client chooses.
  nlohmann::json candidates = nlohmann::json::array();
  for (const store::OrbitRecord& o : orbits) {
    nlohmann::json c = orbit_json(o);
    c["ref"] = orbit_ref(o);
    candidates.push_back(std::move(c));
  }
  nlohmann::json body = {
      {"error",
       {{"code", "ambiguous_orbit"},
        {"message", std::to_string(orbits.size()) + " orbits have the number " + ref +
                        " (the on-board counter repeated); name one by its id, such as " +
                        orbit_ref(orbits.front())},
        {"candidates", std::move(candidates)}}}};
  throw EarlyAnswer{reply(409, body)};
}

}  // namespace staracc::api
