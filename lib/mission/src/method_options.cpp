#include "staracc/mission/method_options.hpp"

namespace staracc::mission {

analysis::MethodOptions method_options(const MissionDictionary& mission) {
  const MissionConstants& c = mission.constants;
  analysis::MethodOptions m;
  m.series.nominal_period_s = c.nominal_sample_period_s;
  m.nea.grid_period_s = c.nominal_sample_period_s;
  m.angle.nominal_angle_deg = c.nominal_inter_boresight_deg;
  m.angle.default_sky_rate_deg_s = c.sky_rate_deg_s;
  // METHODS §4 step 6, the SLERP fallback: neighbours further apart than 1.5 dual
  // periods are a gap, not interpolated.
  m.angle.slerp_max_gap_s = 1.5 * c.dual_sample_period_s;
  return m;
}

}  // namespace staracc::mission
