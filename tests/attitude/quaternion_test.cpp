// SPDX-License-Identifier: Apache-2.0
#include "staracc/attitude/quaternion.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <numbers>
#include <random>
#include <vector>

#include "staracc/attitude/rotation.hpp"

namespace staracc::attitude {
namespace {

Quaternion random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  return normalized({g(rng), g(rng), g(rng), g(rng)});
}

TEST(Quaternion, HamiltonProductMatchesEigen) {
  std::mt19937_64 rng(7);
  for (int i = 0; i < 500; ++i) {
    const Quaternion p = random_unit(rng), q = random_unit(rng);
    const Quaternion r = p * q;
    const Eigen::Quaterniond e =
        Eigen::Quaterniond(p.q0, p.q1, p.q2, p.q3) * Eigen::Quaterniond(q.q0, q.q1, q.q2, q.q3);
    EXPECT_NEAR(r.q0, e.w(), 1e-15);
    EXPECT_NEAR(r.q1, e.x(), 1e-15);
    EXPECT_NEAR(r.q2, e.y(), 1e-15);
    EXPECT_NEAR(r.q3, e.z(), 1e-15);
  }
}

TEST(Quaternion, ConjugateIsTheInverse) {
  std::mt19937_64 rng(8);
  for (int i = 0; i < 200; ++i) {
    const Quaternion q = random_unit(rng);
    const Quaternion e = q * conjugate(q);
    EXPECT_NEAR(e.q0, 1.0, 1e-15);
    EXPECT_NEAR(std::abs(e.q1) + std::abs(e.q2) + std::abs(e.q3), 0.0, 1e-15);
  }
}

TEST(RotationAngle, ExactNearZeroAndNearPi) {
  const Quaternion tiny = from_rotation_vector({1e-12, 0, 0});
  EXPECT_NEAR(rotation_angle(tiny), 1e-12, 1e-24);
  const double near_pi = std::numbers::pi - 1e-9;
  EXPECT_NEAR(rotation_angle(from_rotation_vector({0, near_pi, 0})), near_pi, 1e-12);
  // q and −q are one rotation.
  EXPECT_NEAR(rotation_angle(negated(from_rotation_vector({0.3, 0, 0}))), 0.3, 1e-15);
}

TEST(Slerp, EndpointsMidpointAndShortestArc) {
  const Quaternion a = from_rotation_vector({0, 0, 0.2});
  const Quaternion b = from_rotation_vector({0, 0, 1.0});
  const Quaternion s0 = slerp(a, b, 0), s1 = slerp(a, b, 1), mid = slerp(a, b, 0.5);
  EXPECT_NEAR(dot(s0, a), 1.0, 1e-15);
  EXPECT_NEAR(std::abs(dot(s1, b)), 1.0, 1e-15);
  EXPECT_NEAR(to_rotation_vector(mid).z(), 0.6, 1e-14);
  // −b is the same attitude: SLERP must not go the long way round.
  EXPECT_NEAR(to_rotation_vector(slerp(a, negated(b), 0.5)).z(), 0.6, 1e-14);
}

TEST(Slerp, NearlyEqualInputsStayExact) {
  const Quaternion a = from_rotation_vector({0.1, 0.2, 0.3});
  const Quaternion b = a * from_rotation_vector({1e-9, 0, 0});
  const Quaternion m = slerp(a, b, 0.25);
  const Eigen::Vector3d d = to_rotation_vector(conjugate(a) * m);
  EXPECT_NEAR(d.x(), 0.25e-9, 1e-15);
  EXPECT_NEAR(norm(m), 1.0, 1e-15);
}

TEST(SignContinuity, NegatesEachFlippedSample) {
  std::vector<Quaternion> s;
  for (int i = 0; i < 10; ++i) {
    Quaternion q = from_rotation_vector({0, 0, 0.1 * i});
    s.push_back(i % 3 == 1 ? negated(q) : q);
  }
  s[0] = negated(s[0]);  // a negative scalar at the start is kept, and followed
  EXPECT_EQ(make_sign_continuous(s), 6u);
  for (std::size_t i = 1; i < s.size(); ++i) EXPECT_GT(dot(s[i], s[i - 1]), 0) << i;
  EXPECT_LT(s[0].q0, 0);
}

}  // namespace
}  // namespace staracc::attitude
