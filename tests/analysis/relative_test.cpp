// SPDX-License-Identifier: Apache-2.0
#include "staracc/analysis/relative.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <string>

#include "staracc/analysis/interval.hpp"
#include "staracc/attitude/rotation.hpp"
#include "synthetic.hpp"

namespace staracc::analysis {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// PuJiang-1's pair on a wobbling Earth-pointing body: unit B 25.91° from unit A.
sim::Scenario pair(double orbits, std::uint64_t seed) {
  sim::Scenario sc;
  sc.duration_s = orbits * 5700.0;
  sc.seed = seed;
  sc.body_rate_rad_s = {0, -testing::kOrbitRate, 0};
  sc.body_at_start = attitude::from_rotation_vector(Eigen::Vector3d(0.3, -1.1, 0.5));
  sc.wobble_arcsec = 20;  // the platform: cancelled by the relative attitude
  sc.wobble_period_s = 600;
  const attitude::Quaternion mount_a =
      attitude::from_rotation_vector(Eigen::Vector3d(167 * kDeg, 0, 0));
  const double s45 = std::sqrt(0.5);
  sim::TrackerSpec a = testing::quiet_tracker("APS");
  a.mount = mount_a;
  a.exposure_period_s = 0.330;
  a.noise_arcsec = {1.2, 1.2, 8.0};
  sim::TrackerSpec b = testing::quiet_tracker("CCD");
  b.mount = mount_a * attitude::from_rotation_vector(Eigen::Vector3d(s45, s45, 0) * 25.91 * kDeg);
  b.exposure_period_s = 0.247;
  b.noise_arcsec = {1.5, 1.5, 10.0};
  sc.trackers = {a, b};
  return sc;
}

IntervalResult analyze(const sim::SimulatedData& d) {
  IntervalInput in;
  in.units = d.units;
  in.dual = d.dual;
  return analyze_interval(in);
}

TEST(RelativeAttitude, ThePlatformCancelsAndWhiteNoiseHasNoLowBand) {
  const sim::SimulatedData d = sim::simulate(pair(1, 3));
  const IntervalResult r = analyze(d);
  const RelativeResult& rel = r.relative;
  ASSERT_TRUE(rel.outcome.ok) << rel.outcome.reason;
  EXPECT_EQ(rel.runs, 1u);
  EXPECT_EQ(rel.samples, 2850u);
  EXPECT_NEAR(rel.mounting_deg, 25.91, 1e-3);
  ASSERT_TRUE(rel.band.ok) << rel.band.reason;
  EXPECT_EQ(rel.psd.frequency_hz.size(), 129u);
  EXPECT_EQ(rel.psd.segments, 2850u / 128 - 1);
  // δ = −(e_A − M·e_B): its roll is about both units' roll noise, σ_A² + cos²25.9° σ_B²
  // and a little of B's cross-boresight noise; the platform's wobble is gone.
  const double roll = 3 * std::sqrt(64.0 + 100.0 * std::pow(std::cos(25.91 * kDeg), 2) +
                                    2.25 * std::pow(std::sin(25.91 * kDeg), 2));
  EXPECT_NEAR(rel.three_sigma.z, roll, 0.05 * roll);
  for (auto [white, low, all] :
       {std::tuple{rel.white_3sigma.x, rel.low_3sigma.x, rel.three_sigma.x},
        std::tuple{rel.white_3sigma.z, rel.low_3sigma.z, rel.three_sigma.z}}) {
    EXPECT_NEAR(white, all, 0.05 * all);
    EXPECT_LT(low, 0.35 * all);
  }
  EXPECT_EQ(rel.residuals.size(), rel.samples);
}

// METHODS §7's claim: slow errors that the sliding window follows are in the relative
// attitude, and the split gives each unit's full-band roll error.
TEST(RelativeAttitude, ThePerUnitSplitRecoversEachUnitsRollErrorWhereTheWindowIsLow) {
  sim::Scenario sc = pair(3, 5);
  // Slow errors in each unit's white-noise proportions, as the split assumes.
  sc.trackers[0].slow_error_arcsec = {1.5, 1.5, 10.0};
  sc.trackers[0].slow_error_period_s = 400;
  sc.trackers[1].slow_error_arcsec = {1.9, 1.9, 12.5};
  sc.trackers[1].slow_error_period_s = 700;
  const sim::SimulatedData d = sim::simulate(sc);
  const IntervalResult r = analyze(d);
  const PerUnitSplit& split = r.relative.per_unit;
  ASSERT_TRUE(split.outcome.ok) << split.outcome.reason;
  for (std::size_t u = 0; u < 2; ++u) {
    const double truth = d.truth.units[u].error_3sigma_arcsec.z;
    const double window = r.units[u].total.total.z;
    const double recovered = u == 0 ? split.a.z : split.b.z;
    EXPECT_LT(window, 0.85 * truth) << r.units[u].name << ": the window is not low here";
    EXPECT_NEAR(recovered, truth, 0.05 * truth)
        << r.units[u].name << ": window " << window << ", ratio " << split.ratio;
    // Across the boresight a small difference of large terms: looser (METHODS §7).
    const Axes& cross = u == 0 ? split.a : split.b;
    const Axes& want = d.truth.units[u].error_3sigma_arcsec;
    EXPECT_NEAR(cross.x, want.x, 0.15 * want.x) << r.units[u].name;
    EXPECT_NEAR(cross.y, want.y, 0.15 * want.y) << r.units[u].name;
  }
}

TEST(RelativeAttitude, WithoutOverlappingSeriesItIsInsufficientAndWithOneUnitThereIsNoPair) {
  sim::Scenario sc = pair(0.2, 4);
  sc.trackers[1].invalid = {{0, 1e6}};
  const IntervalResult r = analyze(sim::simulate(sc));
  EXPECT_FALSE(r.relative.outcome.ok);
  EXPECT_NE(r.relative.outcome.reason.find("insufficient data"), std::string::npos)
      << r.relative.outcome.reason;
  EXPECT_FALSE(r.relative.per_unit.outcome.ok);

  IntervalInput one;
  one.units = {sim::simulate(pair(0.2, 4)).units[0]};
  one.unit_b.clear();
  const IntervalResult single = analyze_interval(one);
  EXPECT_NE(single.relative.outcome.reason.find("no pair"), std::string::npos);
}

}  // namespace
}  // namespace staracc::analysis
