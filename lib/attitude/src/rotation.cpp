// SPDX-License-Identifier: Apache-2.0
#include "staracc/attitude/rotation.hpp"

#include <algorithm>
#include <cmath>

namespace staracc::attitude {

Eigen::Matrix3d attitude_matrix(const Quaternion& q) {
  const double w = q.q0, x = q.q1, y = q.q2, z = q.q3;
  Eigen::Matrix3d a;
  // METHODS §1, paper eq. 3 with A13 = 2(q1q3 − q0q2) (the paper prints +).
  a << w * w + x * x - y * y - z * z, 2 * (x * y + w * z), 2 * (x * z - w * y),  //
      2 * (x * y - w * z), w * w - x * x + y * y - z * z, 2 * (y * z + w * x),   //
      2 * (x * z + w * y), 2 * (y * z - w * x), w * w - x * x - y * y + z * z;
  return a;
}

SensorAngles sensor_angles(const Eigen::Matrix3d& a) {
  // asin is only defined on [−1, 1]; rounding can put |A23| a few ulp above 1.
  const double a23 = std::clamp(a(1, 2), -1.0, 1.0);
  return {std::asin(a23), std::atan2(-a(0, 2), a(2, 2)), std::atan2(-a(1, 0), a(1, 1))};
}

namespace {

// Below this, the odd Taylor series to the fifth power are exact to rounding: the
// first term left out is under 1e-18 of the result, far below one ulp.
constexpr double kSmall = 1e-3;

// asin(s) = s + s³/6 + 3s⁵/40 + O(s⁷)
double asin_small(double s) {
  const double s2 = s * s;
  return s * (1.0 + s2 * (1.0 / 6.0 + s2 * (3.0 / 40.0)));
}

// atan(r) = r − r³/3 + r⁵/5 − O(r⁷)
double atan_small(double r) {
  const double r2 = r * r;
  return r * (1.0 + r2 * (-1.0 / 3.0 + r2 * (1.0 / 5.0)));
}

}  // namespace

SensorAngles sensor_angles(const Quaternion& q) {
  const double w = q.q0, x = q.q1, y = q.q2, z = q.q3;
  const double a13 = 2 * (x * z - w * y);
  const double a21 = 2 * (x * y - w * z);
  const double a22 = w * w - x * x + y * y - z * z;
  const double a23 = std::clamp(2 * (y * z + w * x), -1.0, 1.0);
  const double a33 = w * w - x * x - y * y + z * z;
  // Epoch differences and window residuals are rotations of arcseconds, and this is
  // their hot path: there the series replace asin and atan2 at a fraction of the cost.
  if (a22 > 0 && a33 > 0 && std::abs(a23) < kSmall && std::abs(a13) < kSmall * a33 &&
      std::abs(a21) < kSmall * a22) {
    return {asin_small(a23), atan_small(-a13 / a33), atan_small(-a21 / a22)};
  }
  return {std::asin(a23), std::atan2(-a13, a33), std::atan2(-a21, a22)};
}

Eigen::Vector3d boresight(const Quaternion& q) {
  const double w = q.q0, x = q.q1, y = q.q2, z = q.q3;
  return {2 * (x * z + w * y), 2 * (y * z - w * x), w * w - x * x - y * y + z * z};
}

Quaternion from_rotation_vector(const Eigen::Vector3d& theta) {
  const double angle = theta.norm();
  // sin(angle/2)/angle, by its Taylor series where the quotient loses digits.
  const double k = angle < 1e-4 ? 0.5 - angle * angle / 48.0 : std::sin(angle / 2) / angle;
  return {std::cos(angle / 2), k * theta.x(), k * theta.y(), k * theta.z()};
}

Eigen::Vector3d to_rotation_vector(const Quaternion& q) {
  const Quaternion p = q.q0 < 0 ? negated(q) : q;
  const double v = std::sqrt(p.q1 * p.q1 + p.q2 * p.q2 + p.q3 * p.q3);
  const double angle = 2.0 * std::atan2(v, p.q0);
  // angle / sin(angle/2), by its Taylor series near zero.
  const double k = v < 1e-8 ? 2.0 / p.q0 : angle / v;
  return {k * p.q1, k * p.q2, k * p.q3};
}

}  // namespace staracc::attitude
