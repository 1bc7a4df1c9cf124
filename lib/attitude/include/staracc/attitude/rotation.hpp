// SPDX-License-Identifier: Apache-2.0
#pragma once
// The matrix side of attitude (METHODS §1): the attitude matrix A(q), the three
// sensor-axis angles, the boresight, and rotation vectors. Includes Eigen; include it
// from .cpp files, not from widely used headers.

#include <Eigen/Core>

#include "staracc/attitude/quaternion.hpp"

namespace staracc::attitude {

// A(q) of METHODS §1 (paper eq. 3 with its A13 sign corrected). A maps a J2000 vector
// into sensor axes; A(p ⊗ q) = A(q)·A(p). It is the transpose of Eigen's
// Quaterniond(q0, q1, q2, q3).toRotationMatrix().
Eigen::Matrix3d attitude_matrix(const Quaternion& q);

// Angles in radians about the sensor axes, by the axis turned about (METHODS §1):
//   x = asin(A23), y = atan2(−A13, A33), z (boresight, roll) = atan2(−A21, A22).
// For a small rotation, A ≈ I − [θ×] and these are θ's components.
struct SensorAngles {
  double x = 0, y = 0, z = 0;
};
SensorAngles sensor_angles(const Eigen::Matrix3d& a);

// sensor_angles(attitude_matrix(q)) without forming the unused entries.
SensorAngles sensor_angles(const Quaternion& q);

// The boresight (+Z sensor axis) in J2000: the third row of A(q) (paper eq. 8, 9).
Eigen::Vector3d boresight(const Quaternion& q);

// The unit quaternion of a rotation by |θ| about θ/|θ|, θ in radians, such that
// A(q) ≈ I − [θ×] for small θ. Exact at θ = 0 (Taylor series of sin(|θ|/2)/|θ|).
Quaternion from_rotation_vector(const Eigen::Vector3d& theta);

// The rotation vector θ of a unit quaternion, the inverse of from_rotation_vector
// (for |θ| < π; q and −q give the same θ).
Eigen::Vector3d to_rotation_vector(const Quaternion& q);

}  // namespace staracc::attitude
