// SPDX-License-Identifier: Apache-2.0
#include "staracc/mission/method_options.hpp"

#include <cmath>

namespace staracc::mission {
namespace {

// METHODS §3: W = the window's duration / the sampling period.
std::size_t window_samples(double window_s, double period_s) {
  return static_cast<std::size_t>(std::lround(window_s / period_s));
}

// The mode values (0–255, the store's mode) for which the tracking rule holds.
std::bitset<256> tracking_modes(const StatusRule& rule) {
  std::bitset<256> modes;
  for (std::size_t m = 0; m < modes.size(); ++m) modes[m] = rule.holds(m);
  return modes;
}

}  // namespace

analysis::MethodOptions method_options(const MissionDictionary& mission) {
  const MissionConstants& c = mission.constants;
  analysis::MethodOptions m;
  m.series.nominal_period_s = c.nominal_sample_period_s;
  m.nea.grid_period_s = c.nominal_sample_period_s;
  m.total.window = window_samples(c.window_s, c.nominal_sample_period_s);
  m.nea.detrend_window = m.total.window;  // METHODS §2 step 8: W as in §3
  m.angle.nominal_angle_deg = c.nominal_inter_boresight_deg;
  m.angle.default_sky_rate_deg_s = c.sky_rate_deg_s;
  // METHODS §4 step 6, the SLERP fallback: neighbours further apart than 1.5 dual
  // periods are a gap, not interpolated.
  m.angle.slerp_max_gap_s = 1.5 * c.dual_sample_period_s;
  // METHODS §4, first paragraph: a pair without dual-unit packets forms its samples from
  // unit A's 2 s series, their argument of latitude from §5's clock.
  m.angle.form_from_series = mission.packet_of(PacketKind::kDual) == nullptr &&
                             !mission.unit_a().empty() && !mission.unit_b().empty();
  m.angle.orbit_period_s = c.orbit_period_s;
  m.angle.node_unix = c.node_unix.value_or(0.0);
  for (std::size_t u = 0; u < mission.units.size(); ++u) {
    const UnitInfo& unit = mission.units[u];
    analysis::UnitTiming t;
    t.period_s = unit.period_s;
    t.window = window_samples(c.window_s, unit.period_s);
    for (const PacketLayout& p : mission.packets) {
      if (p.kind == PacketKind::kAttitude && p.unit == u)
        t.tracking_modes = tracking_modes(p.tracking);
    }
    m.units[unit.name] = t;
  }
  return m;
}

}  // namespace staracc::mission
