// SPDX-License-Identifier: Apache-2.0
#include "staracc/attitude/quaternion.hpp"

namespace staracc::attitude {

double rotation_angle(const Quaternion& q) {
  const double v = std::sqrt(q.q1 * q.q1 + q.q2 * q.q2 + q.q3 * q.q3);
  return 2.0 * std::atan2(v, std::abs(q.q0));
}

Quaternion slerp(const Quaternion& a, const Quaternion& b, double s) {
  double cos_half = dot(a, b);
  const Quaternion bb = cos_half < 0 ? negated(b) : b;
  cos_half = std::abs(cos_half);
  // Below 1e-6 rad between the two, sin(angle) loses digits; linear interpolation is
  // then exact to 1e-12, better than the int32 × 2^-30 telemetry resolution.
  if (cos_half > 1.0 - 1e-12) {
    return normalized({a.q0 + s * (bb.q0 - a.q0), a.q1 + s * (bb.q1 - a.q1),
                       a.q2 + s * (bb.q2 - a.q2), a.q3 + s * (bb.q3 - a.q3)});
  }
  const double half = std::acos(cos_half);
  const double sin_half = std::sin(half);
  const double wa = std::sin((1 - s) * half) / sin_half;
  const double wb = std::sin(s * half) / sin_half;
  return normalized({wa * a.q0 + wb * bb.q0, wa * a.q1 + wb * bb.q1, wa * a.q2 + wb * bb.q2,
                     wa * a.q3 + wb * bb.q3});
}

std::size_t make_sign_continuous(std::span<Quaternion> series) {
  std::size_t flipped = 0;
  for (std::size_t i = 1; i < series.size(); ++i) {
    if (dot(series[i], series[i - 1]) < 0) {
      series[i] = negated(series[i]);
      ++flipped;
    }
  }
  return flipped;
}

}  // namespace staracc::attitude
