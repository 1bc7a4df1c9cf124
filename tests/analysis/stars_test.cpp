// SPDX-License-Identifier: Apache-2.0
#include "staracc/analysis/stars.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "synthetic.hpp"

namespace staracc::analysis {
namespace {

TEST(StarStatistics, NeaFallsWithTheSquareRootOfTheStarCount) {
  sim::TrackerSpec t = testing::quiet_tracker("A");
  t.noise_arcsec = {1.0, 1.0, 7.0};
  t.noise_scales_with_stars = true;
  t.reference_stars = 9;
  t.mean_attitude_stars = 10;
  t.star_swing = 6;
  const sim::SimulatedData d = sim::simulate(testing::one_unit(60000, t, 31));
  const PreparedSeries s = testing::prepared(d);
  const auto inc = nea_increments(s, NeaOptions{});
  const StarStatistics st = star_statistics(d.units[0].aux, inc);
  ASSERT_TRUE(st.outcome.ok);
  ASSERT_TRUE(st.fit.ok) << st.fit.reason;
  // nea(N) = 3·√2·σ(N) with σ(N) = σ₉·√(9/N): k = 3·√2·σ₉·3.
  const double kz = 3 * std::sqrt(2.0) * 7.0 * 3.0;
  EXPECT_NEAR(st.k.z, kz, 0.05 * kz);
  EXPECT_NEAR(st.k.x, kz / 7.0, 0.05 * kz / 7.0);
  std::size_t bins_with_data = 0;
  for (const StarBin& b : st.bins) {
    if (!b.outcome.ok) continue;
    ++bins_with_data;
    EXPECT_GE(b.mean_stars, b.low);
    if (b.high != 0) {
      EXPECT_LE(b.mean_stars, b.high);
    }
    EXPECT_NEAR(b.nea.z, kz / std::sqrt(b.mean_stars), 0.15 * kz / std::sqrt(b.mean_stars))
        << "bin " << b.low;
  }
  EXPECT_GE(bins_with_data, 4u);
}

TEST(StarStatistics, CountsAndDetectionRatio) {
  std::vector<telemetry::AuxSample> aux;
  for (int i = 0; i < 10; ++i) {
    telemetry::AuxSample a;
    a.time = 2.0 * i;
    a.stars = telemetry::StarCounts{i < 5 ? 6 : 9, 10, i < 5 ? 5 : 8};
    aux.push_back(a);
  }
  aux.push_back(telemetry::AuxSample{});  // no star counts: not counted
  const StarStatistics st = star_statistics(aux, {});
  ASSERT_TRUE(st.outcome.ok);
  EXPECT_EQ(st.samples, 10u);
  EXPECT_DOUBLE_EQ(st.detected.mean, 7.5);
  EXPECT_EQ(st.detected.min, 6);
  EXPECT_EQ(st.detected.max, 9);
  EXPECT_DOUBLE_EQ(st.attitude.mean, 6.5);
  EXPECT_DOUBLE_EQ(st.detection_ratio_mean, 0.75);
  EXPECT_DOUBLE_EQ(st.share_ratio_at_least_070, 0.5);
  EXPECT_FALSE(st.fit.ok);
}

TEST(StarStatistics, NoCountsIsInsufficient) {
  const StarStatistics st = star_statistics({}, {});
  EXPECT_FALSE(st.outcome.ok);
  EXPECT_NE(st.outcome.reason.find("insufficient data"), std::string::npos);
}

}  // namespace
}  // namespace staracc::analysis
