// SPDX-License-Identifier: Apache-2.0
#include "staracc/analysis/interval.hpp"

#include <gtest/gtest.h>

#include "staracc/sim/scenario.hpp"

namespace staracc::analysis {
namespace {

IntervalInput input_of(sim::SimulatedData& d) {
  IntervalInput in;
  in.units = d.units;
  in.dual = d.dual;
  return in;
}

TEST(AnalyzeInterval, OneSimulatedOrbitRecoversEachUnitsNoise) {
  sim::SimulatedData d = sim::simulate(sim::pujiang1_scenario(1.0, 41));
  const IntervalResult r = analyze_interval(input_of(d));
  ASSERT_EQ(r.units.size(), 2u);
  for (std::size_t u = 0; u < 2; ++u) {
    const UnitResult& ur = r.units[u];
    const sim::UnitTruth& truth = d.truth.units[u];
    ASSERT_TRUE(ur.nea.outcome.ok) << ur.name << ": " << ur.nea.outcome.reason;
    EXPECT_NEAR(ur.nea.nea_white.x, truth.noise_3sigma_arcsec.x, 0.1 * truth.noise_3sigma_arcsec.x)
        << ur.name;
    EXPECT_NEAR(ur.nea.nea_white.z, truth.noise_3sigma_arcsec.z, 0.1 * truth.noise_3sigma_arcsec.z)
        << ur.name;
    ASSERT_TRUE(ur.total.outcome.ok);
    ASSERT_TRUE(ur.lsfe_outcome.ok);
    // The field-of-view error is in the total and so in the LSFE.
    EXPECT_GT(ur.lsfe.z, 0.5 * 3 * truth.fov_error_amplitude_arcsec.z / std::sqrt(2.0)) << ur.name;
    ASSERT_TRUE(ur.sky_rate_deg_s.has_value());
    EXPECT_NEAR(*ur.sky_rate_deg_s, 0.06, 0.005);
    EXPECT_TRUE(ur.stars.outcome.ok);
  }
  // The CCD's two invalid minutes split its series.
  EXPECT_EQ(r.units[1].segments, 2u);
  EXPECT_EQ(r.units[1].preparation.invalid_flag, 60u);
  ASSERT_TRUE(r.angle.outcome.ok);
  ASSERT_TRUE(r.angle.aligned.outcome.ok);
  EXPECT_NEAR(r.angle.aligned.angle_3sigma_arcsec, d.truth.angle_error_3sigma_arcsec,
              0.15 * d.truth.angle_error_3sigma_arcsec);
  EXPECT_GT(r.angle.angle_3sigma_arcsec, r.angle.aligned.angle_3sigma_arcsec);
}

TEST(AnalyzeInterval, TheIntervalIsHalfOpen) {
  sim::SimulatedData d = sim::simulate(sim::pujiang1_scenario(0.2, 42));
  IntervalInput in = input_of(d);
  const double t0 = d.units[0].attitude.front().time;
  in.from = t0 + 100;
  in.to = t0 + 400;
  const IntervalResult r = analyze_interval(in);
  EXPECT_DOUBLE_EQ(r.from, t0 + 100);
  for (const UnitResult& u : r.units) {
    EXPECT_GE(u.samples, 149u);
    EXPECT_LE(u.samples, 151u);
  }
}

TEST(AnalyzeInterval, AnEmptyIntervalIsInsufficientEverywhere) {
  sim::SimulatedData d = sim::simulate(sim::pujiang1_scenario(0.1, 43));
  IntervalInput in = input_of(d);
  in.from = 0;
  in.to = 10;
  const IntervalResult r = analyze_interval(in);
  for (const UnitResult& u : r.units) {
    EXPECT_EQ(u.samples, 0u);
    EXPECT_FALSE(u.nea.outcome.ok);
    EXPECT_FALSE(u.total.outcome.ok);
    EXPECT_FALSE(u.lsfe_outcome.ok);
    EXPECT_FALSE(u.stars.outcome.ok);
  }
  EXPECT_FALSE(r.angle.outcome.ok);
}

}  // namespace
}  // namespace staracc::analysis
