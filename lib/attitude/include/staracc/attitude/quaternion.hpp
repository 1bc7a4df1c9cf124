// SPDX-License-Identifier: Apache-2.0
#pragma once
// Attitude quaternions as the ICD and METHODS §1 define them: scalar first,
// q = [q0, q1, q2, q3], composed with the Hamilton product (the product of Eigen's
// Quaterniond). A plain struct with no Eigen, so that sample types can hold one
// without pulling linear algebra into every file; the matrix side is rotation.hpp.

#include <cmath>
#include <span>

namespace staracc::attitude {

struct Quaternion {
  double q0 = 1, q1 = 0, q2 = 0, q3 = 0;  // q0 is the scalar part

  friend bool operator==(const Quaternion&, const Quaternion&) = default;
};

// Hamilton product p ⊗ q.
constexpr Quaternion operator*(const Quaternion& p, const Quaternion& q) {
  return {p.q0 * q.q0 - p.q1 * q.q1 - p.q2 * q.q2 - p.q3 * q.q3,
          p.q0 * q.q1 + p.q1 * q.q0 + p.q2 * q.q3 - p.q3 * q.q2,
          p.q0 * q.q2 - p.q1 * q.q3 + p.q2 * q.q0 + p.q3 * q.q1,
          p.q0 * q.q3 + p.q1 * q.q2 - p.q2 * q.q1 + p.q3 * q.q0};
}

// The conjugate, which is the inverse of a unit quaternion (METHODS §1).
constexpr Quaternion conjugate(const Quaternion& q) { return {q.q0, -q.q1, -q.q2, -q.q3}; }

constexpr double dot(const Quaternion& p, const Quaternion& q) {
  return p.q0 * q.q0 + p.q1 * q.q1 + p.q2 * q.q2 + p.q3 * q.q3;
}

inline double norm(const Quaternion& q) { return std::sqrt(dot(q, q)); }

// q / |q|. The caller guarantees |q| > 0 (prepared series have |q| within 1 ± 0.001).
inline Quaternion normalized(const Quaternion& q) {
  const double n = norm(q);
  return {q.q0 / n, q.q1 / n, q.q2 / n, q.q3 / n};
}

constexpr Quaternion negated(const Quaternion& q) { return {-q.q0, -q.q1, -q.q2, -q.q3}; }

inline bool is_finite(const Quaternion& q) {
  return std::isfinite(q.q0) && std::isfinite(q.q1) && std::isfinite(q.q2) && std::isfinite(q.q3);
}

// The rotation angle of a unit quaternion, in [0, π] rad, exact near 0 and near π
// (atan2 of the vector and scalar norms instead of acos of q0).
double rotation_angle(const Quaternion& q);

// Spherical linear interpolation between unit quaternions a (s = 0) and b (s = 1),
// along the shorter arc (b is negated when a · b < 0, since q and −q are one attitude).
// Near-equal inputs fall back to normalised linear interpolation, which agrees with
// SLERP to O(angle²) and avoids dividing by sin(angle) ≈ 0.
Quaternion slerp(const Quaternion& a, const Quaternion& b, double s);

// Makes the signs continuous in place: negates q_i when q_i · q_{i−1} < 0 (METHODS §1),
// so that component-wise fits and splines see a smooth curve. Returns how many were
// negated.
std::size_t make_sign_continuous(std::span<Quaternion> series);

}  // namespace staracc::attitude
