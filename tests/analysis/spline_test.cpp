// SPDX-License-Identifier: Apache-2.0
#include "staracc/analysis/spline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "staracc/attitude/rotation.hpp"

namespace staracc::analysis {
namespace {

TEST(QuaternionSpline, PassesThroughItsKnots) {
  std::vector<double> t;
  std::vector<attitude::Quaternion> q;
  for (int i = 0; i < 20; ++i) {
    t.push_back(2.0 * i + 0.3 * std::sin(i));
    q.push_back(attitude::from_rotation_vector({0.01 * i, 0.002 * i * i, -0.03 * i}));
  }
  const QuaternionSpline s(t, q);
  for (std::size_t i = 0; i < t.size(); ++i) {
    const attitude::Quaternion v = s(t[i]);
    EXPECT_NEAR(attitude::dot(v, q[i]), 1.0, 1e-14) << i;
  }
}

TEST(QuaternionSpline, FollowsASmoothRotationBetweenUnevenKnots) {
  // 0.06 °/s, sampled with the jitter of a 330 ms exposure: the interpolation error
  // must be far below an arcsecond.
  const double rate = 0.06 * M_PI / 180.0;
  auto truth = [&](double t) {
    return attitude::from_rotation_vector({rate * t, 0.3 * rate * t, 0});
  };
  std::vector<double> t;
  std::vector<attitude::Quaternion> q;
  for (int i = 0; i < 60; ++i) {
    t.push_back(2.0 * i - std::fmod(2.0 * i, 0.33));
    q.push_back(truth(t.back()));
  }
  const QuaternionSpline s(t, q);
  for (double x = t.front(); x <= t.back(); x += 0.7) {
    const double err = attitude::rotation_angle(attitude::conjugate(truth(x)) * s(x));
    EXPECT_LT(err * 206264.8, 1e-3) << "at t = " << x;
  }
}

TEST(QuaternionSpline, TwoKnotsInterpolateLinearly) {
  const std::vector<double> t{0, 2};
  const std::vector<attitude::Quaternion> q{attitude::from_rotation_vector({0, 0, 0}),
                                            attitude::from_rotation_vector({0, 0, 1e-4})};
  const QuaternionSpline s(t, q);
  EXPECT_NEAR(attitude::to_rotation_vector(s(1.0)).z(), 0.5e-4, 1e-12);
}

}  // namespace
}  // namespace staracc::analysis
