// SPDX-License-Identifier: Apache-2.0
#include "staracc/analysis/coverage.hpp"

#include <gtest/gtest.h>

namespace staracc::analysis {
namespace {

// One 95-minute orbit of 2 s samples from t = 0, without those of [from, to).
UnitInput unit_without(const std::string& name, double from, double to) {
  UnitInput u;
  u.name = name;
  for (double t = 0; t < 5700; t += 2) {
    if (t >= from && t < to) continue;
    u.attitude.push_back({t, {1, 0, 0, 0}, true, 2});
  }
  return u;
}

TEST(Coverage, AWholeOrbitIsCompleteAndAGapOrAMissingUnitSaysWhy) {
  IntervalInput in;
  in.units.push_back(unit_without("APS", -1, -1));
  const ExpectedUnit units[] = {{"APS", 2, {}}, {"CCD", 2, {}}};
  const IntervalCoverage whole = interval_coverage(in, 0, 5700, {units, 1}, std::nullopt);
  ASSERT_EQ(whole.units.size(), 1u);
  EXPECT_EQ(whole.units[0].expected, 2850u);
  EXPECT_EQ(whole.units[0].received, 2850u);
  EXPECT_DOUBLE_EQ(whole.units[0].share, 1.0);
  EXPECT_DOUBLE_EQ(whole.units[0].longest_gap_s, 2.0);
  EXPECT_TRUE(whole.complete());
  EXPECT_FALSE(whole.dual.has_value());

  // 1400 s missing from 3000 s: 2150 of 2850 (75.4 %), and a gap of 1402 s from 2998.
  in.units[0] = unit_without("APS", 3000, 4400);
  const IntervalCoverage gap = interval_coverage(in, 0, 5700, units, std::nullopt);
  ASSERT_EQ(gap.units.size(), 2u);
  EXPECT_EQ(gap.units[0].received, 2150u);
  EXPECT_NEAR(gap.units[0].share, 2150.0 / 2850, 1e-12);
  EXPECT_DOUBLE_EQ(gap.units[0].longest_gap_s, 1402.0);
  EXPECT_DOUBLE_EQ(gap.units[0].longest_gap_from, 2998.0);
  // The CCD has nothing: none received, the whole orbit its gap.
  EXPECT_EQ(gap.units[1].received, 0u);
  EXPECT_DOUBLE_EQ(gap.units[1].share, 0.0);
  EXPECT_DOUBLE_EQ(gap.units[1].longest_gap_s, 5700.0);
  EXPECT_FALSE(gap.complete());
  ASSERT_EQ(gap.shortfalls.size(), 4u);
  EXPECT_EQ(gap.shortfalls[0], "APS: 2150 of 2850 samples (75.4 %), below 95.0 %");
  EXPECT_EQ(gap.shortfalls[1],
            "APS: no sample for 1402 s from 1970-01-01T00:49:58.000Z, over 600 s");
  EXPECT_EQ(gap.shortfalls[2], "CCD: 0 of 2850 samples (0.0 %), below 95.0 %");

  // A short gap is within the rules; a looser share lets 75 % pass, the gap still not.
  in.units[0] = unit_without("APS", 3000, 3100);
  EXPECT_TRUE(interval_coverage(in, 0, 5700, {units, 1}, std::nullopt).complete());
  in.units[0] = unit_without("APS", 3000, 4400);
  const IntervalCoverage loose =
      interval_coverage(in, 0, 5700, {units, 1}, std::nullopt, {0.7, 600});
  ASSERT_EQ(loose.shortfalls.size(), 1u);
  EXPECT_NE(loose.shortfalls[0].find("no sample for 1402 s"), std::string::npos);
}

// #29: an orbit received whole but flagged invalid throughout is partial, and says why;
// samples not tracking count as not usable too, by the unit's own tracking rule.
TEST(Coverage, AnOrbitReceivedWholeButInvalidIsPartialWithTheReason) {
  IntervalInput in;
  in.units.push_back(unit_without("APS", -1, -1));
  for (auto& s : in.units[0].attitude) s.valid = false;
  const ExpectedUnit units[] = {{"APS", 2, SeriesOptions{}}};
  const IntervalCoverage invalid = interval_coverage(in, 0, 5700, units, std::nullopt);
  EXPECT_EQ(invalid.units[0].received, 2850u);
  EXPECT_EQ(invalid.units[0].usable, 0u);
  EXPECT_FALSE(invalid.complete());
  ASSERT_EQ(invalid.shortfalls.size(), 1u);
  EXPECT_EQ(invalid.shortfalls[0],
            "APS: 0 of 2850 samples received usable (0.0 %), below 95.0 %: the others are flagged "
            "invalid, not tracking or not a unit quaternion");

  // A tenth not tracking (mode 3): 90 % usable, partial; a rule that takes mode 3 too
  // makes them usable.
  in.units[0] = unit_without("APS", -1, -1);
  for (std::size_t i = 0; i < in.units[0].attitude.size(); i += 10)
    in.units[0].attitude[i].mode = 3;
  EXPECT_FALSE(interval_coverage(in, 0, 5700, units, std::nullopt).complete());
  ExpectedUnit both = units[0];
  both.series.tracking_modes.set(3);
  const IntervalCoverage taken = interval_coverage(in, 0, 5700, {&both, 1}, std::nullopt);
  EXPECT_EQ(taken.units[0].usable, 2850u);
  EXPECT_TRUE(taken.complete());
}

TEST(Coverage, DualSamplesAreCountedAtTheirOwnPeriod) {
  IntervalInput in;
  in.units.push_back(unit_without("APS", -1, -1));
  for (double t = 0; t < 2850; t += 16) {  // the first half of the orbit only
    telemetry::DualSample d;
    d.time = t;
    in.dual.push_back(d);
  }
  const ExpectedUnit units[] = {{"APS", 2, {}}};
  const IntervalCoverage c = interval_coverage(in, 0, 5700, units, 16.0);
  ASSERT_TRUE(c.dual.has_value());
  EXPECT_EQ(c.dual->expected, 356u);  // 5700 / 16 = 356.25
  EXPECT_EQ(c.dual->received, 179u);
  ASSERT_EQ(c.shortfalls.size(), 2u);
  EXPECT_EQ(c.shortfalls[0].rfind("dual: 179 of 356 samples", 0), 0u) << c.shortfalls[0];
}

}  // namespace
}  // namespace staracc::analysis
