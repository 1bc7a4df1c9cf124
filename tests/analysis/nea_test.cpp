#include "staracc/analysis/nea.hpp"

#include <gtest/gtest.h>

#include "synthetic.hpp"

namespace staracc::analysis {
namespace {

using testing::one_unit;
using testing::prepared;
using testing::quiet_tracker;

// 20 000 samples: the 3σ estimate is good to about 1 %, well inside the 5 % asked.
constexpr double kLong = 40000;

TEST(Nea, WhiteNoiseIsRecoveredPerAxisWithinFivePercent) {
  sim::TrackerSpec t = quiet_tracker("A");
  t.noise_arcsec = {1.0, 1.6, 7.0};
  const sim::SimulatedData data = sim::simulate(one_unit(kLong, t, 3));
  const NeaResult r = noise_equivalent_angle(prepared(data));
  ASSERT_TRUE(r.outcome.ok) << r.outcome.reason;
  EXPECT_NEAR(r.nea_white.x, 3.0, 0.05 * 3.0);
  EXPECT_NEAR(r.nea_white.y, 4.8, 0.05 * 4.8);
  EXPECT_NEAR(r.nea_white.z, 21.0, 0.05 * 21.0);
  EXPECT_NEAR(r.nea.x, r.nea_white.x * std::sqrt(2.0), 1e-12);
  EXPECT_EQ(r.coverage.segments, 1u);
  EXPECT_EQ(r.coverage.samples, 20000u);
}

TEST(Nea, NoiseAboutTheBoresightShowsInZAlone) {
  sim::TrackerSpec t = quiet_tracker("A");
  t.noise_arcsec = {0, 0, 8.0};
  const NeaResult r = noise_equivalent_angle(prepared(sim::simulate(one_unit(8000, t, 4))));
  ASSERT_TRUE(r.outcome.ok);
  EXPECT_NEAR(r.nea_white.z, 24.0, 0.1 * 24.0);
  EXPECT_LT(r.nea.x, 0.01 * r.nea.z) << "x = " << r.nea.x;
  EXPECT_LT(r.nea.y, 0.01 * r.nea.z) << "y = " << r.nea.y;
}

TEST(Nea, ExposureJitterIsRemovedByTheSplineAndInflatesRawDifferences) {
  // The OBC reads the latest 330 ms exposure every 2 s, so mid-times are up to one
  // exposure period off the 2 s grid (ICD §4.1).
  sim::TrackerSpec t = quiet_tracker("A");
  t.noise_arcsec = {1.0, 1.0, 7.0};
  t.exposure_period_s = 0.330;
  const PreparedSeries series = prepared(sim::simulate(one_unit(kLong, t, 5)));
  const NeaResult with_spline = noise_equivalent_angle(series);
  NeaOptions raw;
  raw.resample = false;
  const NeaResult without = noise_equivalent_angle(series, raw);
  ASSERT_TRUE(with_spline.outcome.ok);
  EXPECT_NEAR(with_spline.nea_white.x, 3.0, 0.1 * 3.0);
  EXPECT_NEAR(with_spline.nea_white.z, 21.0, 0.1 * 21.0);
  // At 0.06 °/s an unmodelled 0.33 s timing error is up to 71″ of motion.
  EXPECT_GT(without.nea_white.x + without.nea_white.y,
            5 * (with_spline.nea_white.x + with_spline.nea_white.y));
}

TEST(Nea, ShortSegmentsAreLeftOutAndSaidSo) {
  sim::TrackerSpec t = quiet_tracker("A");
  t.noise_arcsec = {1, 1, 7};
  t.invalid = {{16, 40}, {56, 60}};  // leaves segments of 8, 8 and 21 samples
  const NeaResult r = noise_equivalent_angle(prepared(sim::simulate(one_unit(100, t))));
  ASSERT_TRUE(r.outcome.ok);
  EXPECT_EQ(r.coverage.segments, 1u);
  EXPECT_EQ(r.coverage.segments_skipped, 2u);
  EXPECT_EQ(r.coverage.samples_skipped, 16u);
  EXPECT_EQ(r.coverage.samples, 20u);
}

TEST(Nea, TooLittleDataIsInsufficientNotNaN) {
  const NeaResult r = noise_equivalent_angle(
      prepared(sim::simulate(one_unit(10, quiet_tracker("A")))));  // 6 samples
  EXPECT_FALSE(r.outcome.ok);
  EXPECT_NE(r.outcome.reason.find("insufficient data"), std::string::npos) << r.outcome.reason;
  EXPECT_EQ(r.coverage.segments_skipped, 1u);
}

}  // namespace
}  // namespace staracc::analysis
