// SPDX-License-Identifier: Apache-2.0
#pragma once
// The orbits of the store (METHODS §5), found in the dual-unit samples or by a clock.

#include <cstdint>
#include <optional>
#include <vector>

#include "staracc/core/result.hpp"

namespace staracc::store {

struct OrbitRecord {
  std::uint32_t number = 0;
  double start = 0;
  // The next orbit's start once it has arrived, or start + OrbitRules::longest_orbit_s
  // if that is sooner.
  std::optional<double> end;
  double first_arg_lat_deg = 0;
  bool partial = false;        // the start was not received
  bool complete = false;       // samples of a later orbit have arrived
  std::int64_t data_mark = 0;  // samples stored in the orbit; grows with late data
  double changed_at = 0;       // unix seconds
};

// How orbits are found (METHODS §5): from the dual-unit samples' orbit numbers, or,
// for a mission without dual-unit samples, from a configured orbit period and the
// time of an ascending node: orbit n then runs from node + (n - 1) period for one
// period, and holds the samples of any kind whose time falls in it.
struct OrbitClock {
  double period_s = 5700;
  double node_unix = 0;  // the start of orbit 1
};

struct OrbitRules {
  double partial_above_deg = 5;     // a first sample above this argument of latitude: partial
  std::optional<OrbitClock> clock;  // none: the dual-unit samples say
  // METHODS §5: an orbit of the dual-unit samples ends where the next one received
  // starts, but at most this long after its own start (1.25 nominal periods): the
  // samples after it belong to no orbit. A reception gap is not a 16-hour orbit.
  double longest_orbit_s = 1.25 * 5700;
};

class OrbitRepository {
 public:
  virtual ~OrbitRepository() = default;

  // Finds the orbits the samples committed since the last call touch (METHODS §5), by
  // `rules`, and records each with the number of samples it holds; an orbit whose
  // start lies at an argument of latitude above `rules.partial_above_deg` is partial.
  // Returns how many orbits are new or changed. `now_unix` 0 is the wall clock.
  virtual Result<std::size_t> refresh(const OrbitRules& rules, double now_unix) = 0;
  virtual Result<std::vector<OrbitRecord>> all() const = 0;
  virtual Result<std::optional<OrbitRecord>> find(std::uint32_t number) const = 0;
  // Orbits starting in [from, to), at most `limit`: by number from the lowest, with a
  // number above `after`; or, `newest_first`, from the highest, with one below it.
  virtual Result<std::vector<OrbitRecord>> page(std::optional<double> from,
                                                std::optional<double> to,
                                                std::optional<std::uint32_t> after,
                                                std::size_t limit, bool newest_first) const = 0;
};

}  // namespace staracc::store
