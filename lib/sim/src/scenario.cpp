// SPDX-License-Identifier: Apache-2.0
#include <Eigen/Core>
#include <cmath>
#include <numbers>

#include "staracc/attitude/rotation.hpp"
#include "staracc/sim/scenario.hpp"

namespace staracc::sim {

Scenario pujiang1_scenario(double orbits, std::uint64_t seed) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  Scenario sc;
  sc.seed = seed;
  sc.orbit_period_s = 95 * 60.0;
  sc.duration_s = orbits * sc.orbit_period_s;
  // Earth pointing: the body turns once per orbit about the orbit normal (−y body).
  sc.body_rate_rad_s = {0, -2 * std::numbers::pi / sc.orbit_period_s, 0};
  sc.body_at_start = attitude::from_rotation_vector(Eigen::Vector3d(0.3, -1.1, 0.5));
  sc.wobble_arcsec = 20;  // platform stability: slow, followed by the degree-7 window
  sc.wobble_period_s = 600;

  // APS looks 13° off zenith, away from the orbit normal: a boresight sky rate near
  // the 0.06 °/s of ICD §5. The CCD is tilted 25.91° from it about an axis at 45° in
  // the APS x-y plane, so the body's motion has a component in the plane of the two
  // boresights and the exposure misalignment shows in their angle, as in the paper.
  const attitude::Quaternion aps_mount =
      attitude::from_rotation_vector(Eigen::Vector3d((180.0 - 13.0) * kDeg, 0, 0));
  const double s45 = std::sqrt(0.5);
  const attitude::Quaternion tilt =
      attitude::from_rotation_vector(Eigen::Vector3d(s45, s45, 0) * (25.91 * kDeg));

  TrackerSpec aps;
  aps.name = "APS";
  aps.mount = aps_mount;
  aps.exposure_period_s = 0.330;
  aps.exposure_phase_s = 0.11;
  // White noise for about the real-sky NEA the paper measured (3.8″, 3.7″, 27.6″), inside
  // the ICD's 5″/5″/35″ with the CCD a little noisier: a healthy mission by default.
  aps.noise_arcsec = {0.83, 0.81, 6.2};
  aps.noise_scales_with_stars = true;
  aps.mean_attitude_stars = 9;
  aps.star_swing = 4;
  aps.fov_error_arcsec = {0.8, 0.8, 5.0};
  aps.fov_error_period_s = 40;
  aps.mount_temp_mean_c = -5;
  aps.mount_temp_swing_c = 3;

  TrackerSpec ccd;
  ccd.name = "CCD";
  ccd.mount = aps_mount * tilt;
  ccd.exposure_period_s = 0.247;
  ccd.exposure_phase_s = 0.05;
  ccd.noise_arcsec = {0.89, 0.89, 6.1};
  ccd.noise_scales_with_stars = true;
  ccd.mean_attitude_stars = 8;
  ccd.star_swing = 3;
  ccd.fov_error_arcsec = {1.0, 1.0, 7.0};
  ccd.fov_error_period_s = 55;
  ccd.thermal_error_arcsec = 4;  // in the plane of the boresights: moves their angle
  ccd.thermal_axis = {s45, s45, 0};
  ccd.mount_temp_mean_c = -3;
  ccd.mount_temp_swing_c = 4;
  // The Sun near the CCD's field of view for two minutes of each orbit.
  for (double start = 1800; start < sc.duration_s; start += sc.orbit_period_s) {
    ccd.invalid.push_back({start, start + 120});
  }
  sc.trackers = {aps, ccd};
  return sc;
}

}  // namespace staracc::sim
