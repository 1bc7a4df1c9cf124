// SPDX-License-Identifier: Apache-2.0
#include "staracc/analysis/health.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace staracc::analysis {
namespace {

std::vector<telemetry::AttitudeSample> at(std::initializer_list<double> times) {
  std::vector<telemetry::AttitudeSample> v;
  for (double t : times) v.push_back({t, {}, true, 2});
  return v;
}

TEST(UnitHealth, TheLongestGapCountsTheIntervalsEnds) {
  EXPECT_EQ(unit_health(at({100, 102, 104, 150, 152}), {}, 100, 154).longest_gap_s, 46);
  EXPECT_EQ(unit_health(at({100, 102, 104, 150, 152}), {}, 100, 154).longest_gap_from, 104);
  EXPECT_EQ(unit_health(at({130, 132}), {}, 100, 134).longest_gap_s, 30);  // a late start
  EXPECT_EQ(unit_health(at({100, 102}), {}, 100, 200).longest_gap_s, 98);  // an early end
  EXPECT_EQ(unit_health({}, {}, 100, 200).longest_gap_s, 100);             // silent all along
  // Out of order, or partly outside: sorted and clipped first, same answer.
  EXPECT_EQ(unit_health(at({152, 100, 150, 104, 102, 999}), {}, 100, 154).longest_gap_s, 46);
}

TEST(UnitHealth, TheMountingTemperatureRangeOfTheSamplesThatHaveOne) {
  std::vector<telemetry::AuxSample> aux(3);
  aux[0].mount_temp_c = -3.5;
  aux[2].mount_temp_c = 6.0;
  const UnitHealth h = unit_health({}, aux, 0, 1);
  EXPECT_EQ(h.mount_temp_min_c, -3.5);
  EXPECT_EQ(h.mount_temp_max_c, 6.0);
  EXPECT_EQ(h.temperature_samples, 2u);
  EXPECT_FALSE(unit_health({}, std::vector<telemetry::AuxSample>(2), 0, 1).mount_temp_max_c);
}

}  // namespace
}  // namespace staracc::analysis
