// SPDX-License-Identifier: Apache-2.0
#include "staracc/analysis/series.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "staracc/attitude/rotation.hpp"

namespace staracc::analysis {
namespace {

telemetry::AttitudeSample sample(double t, double angle_z = 0, bool valid = true,
                                 std::uint8_t mode = 2) {
  return {t, attitude::from_rotation_vector({0, 0, angle_z}), valid, mode};
}

TEST(PrepareSeries, CountsEachExclusionOnceUnderItsFirstReason) {
  std::vector<telemetry::AttitudeSample> s;
  for (int i = 0; i < 10; ++i) s.push_back(sample(2.0 * i));
  s.push_back(sample(30, 0, false));     // invalid flag
  s.push_back(sample(32, 0, false, 1));  // invalid and acquiring: counted as invalid
  s.push_back(sample(34, 0, true, 1));   // acquisition mode
  telemetry::AttitudeSample bad = sample(36);
  bad.q.q0 = 1.01;  // |q| out of 1 ± 0.001
  s.push_back(bad);
  telemetry::AttitudeSample nan = sample(38);
  nan.q.q1 = std::nan("");
  s.push_back(nan);
  s.push_back(sample(4.0));  // a second sample at t = 4 s
  const PreparedSeries p = prepare_series(s);
  EXPECT_EQ(p.counts.input, 16u);
  EXPECT_EQ(p.counts.invalid_flag, 2u);
  EXPECT_EQ(p.counts.not_tracking, 1u);
  EXPECT_EQ(p.counts.bad_quaternion, 2u);
  EXPECT_EQ(p.counts.duplicate_time, 1u);
  EXPECT_EQ(p.counts.used, 10u);
  ASSERT_EQ(p.segments.size(), 1u);
}

TEST(PrepareSeries, SortsNormalisesAndSplitsAtGapsOverOnePointFivePeriods) {
  std::vector<telemetry::AttitudeSample> s;
  for (double t : {6.0, 0.0, 2.0, 4.0, 7.0, 10.1, 12.0}) s.push_back(sample(t));
  s[1].q = {1.0005, 0, 0, 0};  // within tolerance: normalised
  const PreparedSeries p = prepare_series(s);
  ASSERT_EQ(p.segments.size(), 2u);  // 7 → 10.1 is 3.1 s > 3 s
  EXPECT_EQ(p.segments[0].t, (std::vector<double>{0, 2, 4, 6, 7}));
  EXPECT_EQ(p.segments[1].t, (std::vector<double>{10.1, 12}));
  EXPECT_DOUBLE_EQ(p.segments[0].q[0].q0, 1.0);
}

TEST(PrepareSeries, MakesSignsContinuous) {
  std::vector<telemetry::AttitudeSample> s;
  for (int i = 0; i < 6; ++i) {
    telemetry::AttitudeSample x = sample(2.0 * i, 0.01 * i);
    if (i % 2) x.q = attitude::negated(x.q);
    s.push_back(x);
  }
  const PreparedSeries p = prepare_series(s);
  for (std::size_t i = 1; i < 6; ++i) {
    EXPECT_GT(attitude::dot(p.segments[0].q[i], p.segments[0].q[i - 1]), 0);
  }
}

TEST(PrepareSeries, OrdersUnsortedInputAndRefusesNonFiniteTimes) {
  std::vector<telemetry::AttitudeSample> s;
  for (double t : {8.0, 2.0, std::nan(""), 4.0, 0.0, 6.0}) s.push_back(sample(t, 0.001 * t));
  s.push_back(sample(2.0, 0.5));  // a repeat of t = 2 s received later
  const PreparedSeries p = prepare_series(s);
  ASSERT_EQ(p.segments.size(), 1u);
  EXPECT_EQ(p.segments[0].t, (std::vector<double>{0, 2, 4, 6, 8}));
  EXPECT_EQ(p.counts.bad_quaternion, 1u);
  EXPECT_EQ(p.counts.duplicate_time, 1u);
  // Of the two samples at t = 2 s the first received is kept.
  EXPECT_NEAR(attitude::to_rotation_vector(p.segments[0].q[1]).z(), 0.002, 1e-15);
}

TEST(PrepareSeries, EmptyInputGivesNoSegments) {
  const PreparedSeries p = prepare_series({});
  EXPECT_TRUE(p.segments.empty());
  EXPECT_EQ(p.counts.used, 0u);
}

}  // namespace
}  // namespace staracc::analysis
