// SPDX-License-Identifier: Apache-2.0
#include "staracc/attitude/rotation.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <numbers>
#include <random>

namespace staracc::attitude {
namespace {

Quaternion random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  return normalized({g(rng), g(rng), g(rng), g(rng)});
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

TEST(AttitudeMatrix, IsTheTransposeOfEigensRotationMatrix) {
  std::mt19937_64 rng(11);
  for (int i = 0; i < 500; ++i) {
    const Quaternion q = random_unit(rng);
    const Eigen::Matrix3d r = Eigen::Quaterniond(q.q0, q.q1, q.q2, q.q3).toRotationMatrix();
    EXPECT_LT((attitude_matrix(q) - r.transpose()).cwiseAbs().maxCoeff(), 1e-15)
        << "q = " << q.q0 << " " << q.q1 << " " << q.q2 << " " << q.q3;
  }
}

TEST(AttitudeMatrix, A13CarriesTheCorrectedSign) {
  // A rotation about sensor y by a small +θ: A ≈ I − [θ×] gives A13 = −θ. The paper's
  // printed A13 = 2(q1q3 + q0q2) would give +θ.
  const double theta = 1e-3;
  const Eigen::Matrix3d a = attitude_matrix(from_rotation_vector({0, theta, 0}));
  EXPECT_NEAR(a(0, 2), -theta, 1e-9);
}

TEST(AttitudeMatrix, ComposesInReverseOrder) {
  // A(p ⊗ q) = A(q)·A(p) (METHODS §1).
  std::mt19937_64 rng(12);
  for (int i = 0; i < 1000; ++i) {
    const Quaternion p = random_unit(rng), q = random_unit(rng);
    const Eigen::Matrix3d lhs = attitude_matrix(p * q);
    const Eigen::Matrix3d rhs = attitude_matrix(q) * attitude_matrix(p);
    ASSERT_LT((lhs - rhs).cwiseAbs().maxCoeff(), 1e-14) << "case " << i;
  }
}

TEST(AttitudeMatrix, IsOrthonormalWithNegativeScalarToo) {
  std::mt19937_64 rng(13);
  for (int i = 0; i < 300; ++i) {
    Quaternion q = random_unit(rng);
    if (q.q0 > 0) q = negated(q);
    const Eigen::Matrix3d a = attitude_matrix(q);
    EXPECT_LT((a * a.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_NEAR(a.determinant(), 1.0, 1e-14);
    EXPECT_LT((a - attitude_matrix(negated(q))).cwiseAbs().maxCoeff(), 1e-16);
  }
}

TEST(AttitudeMatrix, SmallRotationIsIdentityMinusSkew) {
  std::mt19937_64 rng(14);
  std::normal_distribution<double> g;
  for (double scale : {1e-8, 1e-6, 1e-4, 1e-3}) {
    for (int i = 0; i < 100; ++i) {
      const Eigen::Vector3d theta(scale * g(rng), scale * g(rng), scale * g(rng));
      const Eigen::Matrix3d err = attitude_matrix(from_rotation_vector(theta)) -
                                  (Eigen::Matrix3d::Identity() - skew(theta));
      // The next term of the series is θθᵀ/2 − |θ|²/2: second order.
      EXPECT_LT(err.cwiseAbs().maxCoeff(), 2.0 * theta.squaredNorm() + 1e-16) << "scale " << scale;
    }
  }
}

TEST(SensorAngles, ReturnTheRotationVectorOfSmallRotations) {
  std::mt19937_64 rng(15);
  std::normal_distribution<double> g;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d theta = 1e-4 * Eigen::Vector3d(g(rng), g(rng), g(rng));
    const SensorAngles a = sensor_angles(from_rotation_vector(theta));
    EXPECT_NEAR(a.x, theta.x(), 1e-7);
    EXPECT_NEAR(a.y, theta.y(), 1e-7);
    EXPECT_NEAR(a.z, theta.z(), 1e-7);
  }
}

TEST(SensorAngles, PureAxisRotationsAreExactAndNamedByTheirAxis) {
  for (double angle : {1e-9, 0.01, 0.5, 1.2}) {
    const SensorAngles x = sensor_angles(from_rotation_vector({angle, 0, 0}));
    const SensorAngles y = sensor_angles(from_rotation_vector({0, angle, 0}));
    const SensorAngles z = sensor_angles(from_rotation_vector({0, 0, angle}));
    EXPECT_NEAR(x.x, angle, 1e-15 + 1e-14 * angle);
    EXPECT_NEAR(y.y, angle, 1e-15 + 1e-14 * angle);
    EXPECT_NEAR(z.z, angle, 1e-15 + 1e-14 * angle);  // z: about the boresight (roll)
    EXPECT_EQ(x.y, 0.0);
    EXPECT_EQ(z.x, 0.0);
  }
}

TEST(SensorAngles, QuaternionFormEqualsMatrixForm) {
  std::mt19937_64 rng(16);
  for (int i = 0; i < 300; ++i) {
    const Quaternion q = random_unit(rng);
    const SensorAngles a = sensor_angles(q), b = sensor_angles(attitude_matrix(q));
    EXPECT_NEAR(a.x, b.x, 1e-14);
    EXPECT_NEAR(a.y, b.y, 1e-14);
    EXPECT_NEAR(a.z, b.z, 1e-14);
    const SensorAngles n = sensor_angles(negated(q));
    EXPECT_NEAR(a.z, n.z, 1e-14);
  }
}

TEST(Boresight, IsTheThirdRowAndUnitLength) {
  std::mt19937_64 rng(17);
  for (int i = 0; i < 200; ++i) {
    const Quaternion q = random_unit(rng);
    const Eigen::Vector3d v = boresight(q);
    EXPECT_LT((v - attitude_matrix(q).row(2).transpose()).cwiseAbs().maxCoeff(), 1e-16);
    EXPECT_NEAR(v.norm(), 1.0, 1e-15);
    // The boresight in sensor axes is +Z.
    EXPECT_LT((attitude_matrix(q) * v - Eigen::Vector3d::UnitZ()).norm(), 1e-14);
  }
}

TEST(RotationVector, RoundTripsNearIdentityTypicalAndNearPi) {
  std::mt19937_64 rng(18);
  std::normal_distribution<double> g;
  for (double magnitude : {0.0, 1e-12, 1e-6, 0.3, 2.0, std::numbers::pi - 1e-6}) {
    for (int i = 0; i < 50; ++i) {
      Eigen::Vector3d axis(g(rng), g(rng), g(rng));
      axis.normalize();
      const Eigen::Vector3d theta = axis * magnitude;
      const Quaternion q = from_rotation_vector(theta);
      EXPECT_NEAR(norm(q), 1.0, 1e-15);
      EXPECT_LT((to_rotation_vector(q) - theta).norm(), 1e-9 * (1 + magnitude))
          << "magnitude " << magnitude;
      // −q is the same rotation.
      EXPECT_LT((to_rotation_vector(negated(q)) - theta).norm(), 1e-9 * (1 + magnitude));
    }
  }
}

}  // namespace
}  // namespace staracc::attitude

namespace staracc::attitude {
namespace {

TEST(SensorAngles, TheSmallAngleSeriesAgreeWithTheLibraryFunctions) {
  // Either side of the 1e-3 switch to the Taylor series, and far below it.
  std::mt19937_64 rng(19);
  std::normal_distribution<double> g;
  for (double scale : {1e-9, 1e-6, 2e-4, 9e-4, 1.1e-3, 1e-2}) {
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector3d theta = scale * Eigen::Vector3d(g(rng), g(rng), g(rng));
      const Quaternion q = from_rotation_vector(theta);
      const Eigen::Matrix3d a = attitude_matrix(q);
      const SensorAngles fast = sensor_angles(q);
      const double x = std::asin(a(1, 2)), y = std::atan2(-a(0, 2), a(2, 2)),
                   z = std::atan2(-a(1, 0), a(1, 1));
      EXPECT_NEAR(fast.x, x, 4e-16 * std::abs(x) + 1e-300) << "scale " << scale;
      EXPECT_NEAR(fast.y, y, 4e-16 * std::abs(y) + 1e-300) << "scale " << scale;
      EXPECT_NEAR(fast.z, z, 4e-16 * std::abs(z) + 1e-300) << "scale " << scale;
    }
  }
}

}  // namespace
}  // namespace staracc::attitude
