// SPDX-License-Identifier: Apache-2.0
#pragma once
// Scenarios for the method tests, built on the simulator: a constant-rate rotation at
// the PuJiang-1 sky rate with the errors each test asks for, and nothing else.

#include <numbers>

#include "staracc/analysis/series.hpp"
#include "staracc/sim/scenario.hpp"

namespace staracc::testing {

inline constexpr double kOrbitRate = 2 * std::numbers::pi / (95 * 60.0);  // rad/s

inline sim::TrackerSpec quiet_tracker(const char* name) {
  sim::TrackerSpec t;
  t.name = name;
  t.noise_arcsec = {0, 0, 0};
  return t;
}

inline sim::Scenario one_unit(double duration_s, const sim::TrackerSpec& tracker,
                              std::uint64_t seed = 1) {
  sim::Scenario sc;
  sc.duration_s = duration_s;
  sc.seed = seed;
  sc.body_rate_rad_s = {0.2 * kOrbitRate, -kOrbitRate, 0.1 * kOrbitRate};
  sc.body_at_start = {0.5, 0.5, -0.5, 0.5};
  sc.trackers = {tracker};
  return sc;
}

inline analysis::PreparedSeries prepared(const sim::SimulatedData& data, std::size_t unit = 0) {
  return analysis::prepare_series(data.units[unit].attitude);
}

}  // namespace staracc::testing
