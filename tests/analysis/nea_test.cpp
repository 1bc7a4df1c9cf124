// SPDX-License-Identifier: Apache-2.0
#include "staracc/analysis/nea.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <tuple>
#include <vector>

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

// METHODS §2 step 8, NOAA-20's case: the platform's rate varies by ±0.6 % of the
// orbit rate over the orbit. The segment mean of step 5 takes that for noise; the
// sliding window's mean does not.
TEST(Nea, DetrendedRecoversTheNoiseWhereTheRateVariesAndThePapersNeaDoesNot) {
  sim::TrackerSpec t = quiet_tracker("A");
  t.noise_arcsec = {0.5, 0.5, 3.0};
  sim::Scenario sc = one_unit(2 * 5700.0, t, 6);
  sc.wobble_period_s = 5700;
  sc.wobble_arcsec = 0.006 * 206264.8;  // 0.6 % of the orbit's turn, as a rate swing
  const sim::SimulatedData data = sim::simulate(sc);
  const NeaResult r = noise_equivalent_angle(prepared(data));
  ASSERT_TRUE(r.outcome.ok) << r.outcome.reason;
  EXPECT_EQ(r.detrend_window, 80u);
  const analysis::Axes truth = data.truth.units[0].noise_3sigma_arcsec;
  for (auto [nea, detrended, want, axis] : {std::tuple{r.nea.x, r.nea_detrended.x, truth.x, "x"},
                                            std::tuple{r.nea.y, r.nea_detrended.y, truth.y, "y"}}) {
    // An increment is the difference of two samples: √2 times their noise.
    const double white = want * std::sqrt(2.0);
    EXPECT_GT(nea, 1.5 * white) << axis;
    EXPECT_NEAR(detrended, white, 0.1 * white) << axis << ": nea " << nea;
  }
  EXPECT_NEAR(r.nea_detrended.z, truth.z * std::sqrt(2.0), 0.1 * truth.z * std::sqrt(2.0));
}

// The window of step 8, k by k, against the formula written out.
TEST(Nea, DetrendingSubtractsEachIncrementsWindowMeanWithinItsSegment) {
  std::vector<AxisSample> inc;
  const std::vector<std::size_t> starts = {0, 200, 250};  // segments of 200, 50 and 120
  for (std::size_t k = 0; k < 370; ++k) {
    const double v = std::sin(0.05 * static_cast<double>(k)) + 0.01 * static_cast<double>(k % 7);
    inc.push_back({static_cast<double>(k), v, -2 * v, 0.5 * v * v});
  }
  constexpr std::size_t kW = 80;
  std::vector<AxisSample> want;
  for (std::size_t seg = 0; seg < starts.size(); ++seg) {
    const std::size_t first = starts[seg];
    const std::size_t m = (seg + 1 < starts.size() ? starts[seg + 1] : inc.size()) - first;
    for (std::size_t k = 0; k < m; ++k) {
      const long s_raw = std::min(std::max(static_cast<long>(k) - static_cast<long>(kW / 2), 0L),
                                  static_cast<long>(m) - static_cast<long>(kW));
      const std::size_t s = m <= kW ? 0 : static_cast<std::size_t>(s_raw);
      const std::size_t n = m <= kW ? m : kW;
      AxisSample mean{0, 0, 0, 0};
      for (std::size_t i = s; i < s + n; ++i) {
        mean.x += inc[first + i].x / static_cast<double>(n);
        mean.y += inc[first + i].y / static_cast<double>(n);
        mean.z += inc[first + i].z / static_cast<double>(n);
      }
      const AxisSample& v = inc[first + k];
      want.push_back({v.time, v.x - mean.x, v.y - mean.y, v.z - mean.z});
    }
  }
  // detrended_three_sigma takes increments whose segment means are already removed,
  // as nea_increments gives them.
  std::vector<AxisSample> dc_free = inc;
  for (std::size_t seg = 0; seg < starts.size(); ++seg) {
    const std::size_t first = starts[seg];
    const std::size_t end = seg + 1 < starts.size() ? starts[seg + 1] : inc.size();
    AxisSample mean{0, 0, 0, 0};
    for (std::size_t i = first; i < end; ++i) {
      mean.x += inc[i].x / static_cast<double>(end - first);
      mean.y += inc[i].y / static_cast<double>(end - first);
      mean.z += inc[i].z / static_cast<double>(end - first);
    }
    for (std::size_t i = first; i < end; ++i) {
      dc_free[i].x -= mean.x;
      dc_free[i].y -= mean.y;
      dc_free[i].z -= mean.z;
    }
  }
  const Axes got = detrended_three_sigma(dc_free, starts, kW);
  const Axes expected = three_sigma(want);
  EXPECT_NEAR(got.x, expected.x, 1e-12);
  EXPECT_NEAR(got.y, expected.y, 1e-12);
  EXPECT_NEAR(got.z, expected.z, 1e-12);
  // With no window wider than a segment, it is the segment mean, as step 5.
  const Axes segment_mean = detrended_three_sigma(dc_free, starts, 1000);
  const Axes step5 = three_sigma(dc_free);
  EXPECT_NEAR(segment_mean.x, step5.x, 1e-12);
  EXPECT_NEAR(segment_mean.z, step5.z, 1e-12);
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
