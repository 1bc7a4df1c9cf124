// SPDX-License-Identifier: Apache-2.0
#pragma once
// A physical model of two star trackers on an Earth-pointing satellite, for demos and
// for tests that check the engine recovers what was put in. Deterministic for a seed.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "staracc/analysis/figures.hpp"
#include "staracc/analysis/interval.hpp"
#include "staracc/attitude/quaternion.hpp"

namespace staracc::sim {

// A span of time, seconds from the scenario start, during which a unit's attitude is
// flagged invalid (the Sun or the Earth in its field of view).
struct Span {
  double from_s = 0, to_s = 0;
};

struct TrackerSpec {
  std::string name;
  // Body to sensor: q_sensor = q_body ⊗ mount, so A(q_sensor) = A(mount)·A(q_body).
  attitude::Quaternion mount;
  // Each unit exposes at its own period; the OBC reads its latest exposure every read
  // period, so exposure mid-times lag the read by up to one exposure period (ICD §4.1).
  // 0 means the exposure is exactly at the read time.
  double exposure_period_s = 0;
  double exposure_phase_s = 0;
  analysis::Axes noise_arcsec{1, 1, 7};  // 1σ white noise per sensor axis, at reference stars
  bool noise_scales_with_stars = false;  // σ·√(reference / N) for N attitude stars
  // From this orbit on (the scenario's numbering) the white noise is times
  // noise_step_factor: a unit degrading from one orbit on, for demos and alert tests.
  std::optional<std::uint32_t> noise_step_orbit;
  double noise_step_factor = 1;
  double reference_stars = 9;
  double mean_attitude_stars = 9;
  double star_swing = 0;              // attitude stars swing by ± this over a 15 min cycle
  analysis::Axes fov_error_arcsec{};  // amplitude of a field-of-view-period sine per axis
  double fov_error_period_s = 40;
  // Errors slower than the sliding window follows (METHODS §7): sines of this period
  // on x, 1/1.37 of it on y and 1/0.71 on z (uncorrelated axes).
  analysis::Axes slow_error_arcsec{};
  double slow_error_period_s = 600;
  double thermal_error_arcsec = 0;              // orbit-period sine in the argument of latitude
  std::array<double, 3> thermal_axis{1, 0, 0};  // about this sensor axis (unit vector)
  double mount_temp_mean_c = -5;
  double mount_temp_swing_c = 0;  // ± over one orbit
  std::vector<Span> invalid;
};

struct Scenario {
  double start_time = 1767225600.0;  // 2026-01-01T00:00:00Z
  double duration_s = 3600;
  double read_period_s = 2.0;        // the OBC reads each unit every 2 s (ICD §4.1)
  std::size_t dual_every_reads = 8;  // and both together every 16 s (ICD §4.3)
  double orbit_period_s = 95 * 60.0;
  // Orbit first_orbit begins at its ascending node at node_epoch; a start later than
  // that continues the count (a data set of February has February's orbit numbers);
  // one earlier counts from first_orbit at the last node before the start.
  double node_epoch = 1767225600.0;
  double node_offset_s = 0;  // and the start is this much further past a node
  std::uint32_t first_orbit = 1;
  attitude::Quaternion body_at_start;  // at the node of first_orbit (node_epoch)
  // Constant body rate in body axes, rad/s; Earth pointing is 2π/period about −y.
  std::array<double, 3> body_rate_rad_s{0, 0, 0};
  double wobble_arcsec = 0;  // slow platform motion about body x, y, z
  double wobble_period_s = 600;
  // The pitch rate varies over the orbit by ± this fraction of the orbit rate, as
  // NOAA-20's does by ±0.006 (METHODS §2 step 8).
  double pitch_rate_swing = 0;
  std::vector<TrackerSpec> trackers;  // trackers[0] is unit A, trackers[1] unit B
  std::uint64_t seed = 1;
};

struct UnitTruth {
  std::string name;
  // 3σ of the white noise actually drawn, per axis: what nea_white should recover.
  analysis::Axes noise_3sigma_arcsec;
  analysis::Axes noise_sigma_at_reference_arcsec;
  analysis::Axes fov_error_amplitude_arcsec;
  analysis::Axes slow_error_amplitude_arcsec;  // of the sines of TrackerSpec
  double slow_error_period_s = 0;              // of the x axis' sine
  // 3σ of the whole error of the unit's samples (noise and every systematic term) per
  // axis: what METHODS §7's per-unit split should recover.
  analysis::Axes error_3sigma_arcsec;
  double thermal_error_arcsec = 0;
  double exposure_period_s = 0;
};

struct Truth {
  std::vector<UnitTruth> units;
  double inter_boresight_deg = 0;  // true angle between the boresights
  // 3σ of the angle between the two measured boresights taken at one moment (unit A's
  // exposure), arcsec: every error but the exposure misalignment, so what the aligned
  // inter-boresight result should recover.
  double angle_error_3sigma_arcsec = 0;
  double sky_rate_deg_s = 0;
  double pitch_rate_swing = 0;  // of the scenario
};

struct SimulatedData {
  std::vector<analysis::UnitInput> units;
  std::vector<std::vector<telemetry::OrbitAngles>> orbit_angles;  // per unit, one per read
  std::vector<telemetry::DualSample> dual;
  Truth truth;
};

SimulatedData simulate(const Scenario& scenario);

// PuJiang-1 as ICD §5 describes it: a 95 min sun-synchronous orbit, Earth pointing with
// slow platform motion, APS (330 ms) and CCD (247 ms) trackers 25.91° apart, noise
// scaled with star count, field-of-view-period errors, an orbit-period thermal term on
// the CCD and a short invalid span per orbit.
Scenario pujiang1_scenario(double orbits, std::uint64_t seed);

}  // namespace staracc::sim
