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
  // A stochastic slow error: per sensor axis a first-order Gauss–Markov process,
  // x_{k+1} = φ·x_k + √(1 − φ²)·σ·w_k with φ = exp(−Δt/τ), of standard deviation σ
  // (arcsec) and correlation time τ. Off where σ is 0.
  analysis::Axes gauss_markov_arcsec{};
  double gauss_markov_tau_s = 600;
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
  // Systematic errors of the seed's own: with s above 0, every systematic sine (field
  // of view, slow, thermal) has a phase drawn uniformly over a turn and its amplitude
  // times a factor drawn uniformly from [1 − s, 1 + s], per unit and axis. They and the
  // Gauss–Markov errors come from a generator of their own, so a seed's white noise is
  // the same with them or without. 0: the fixed functions of time of before.
  double vary_systematics = 0;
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

// One unit's truth over one orbit: per sensor axis, the 3σ of each error term over
// the unit's valid samples in the orbit (a term's mean removed, as a 3σ figure does).
struct OrbitUnitTruth {
  std::string name;
  std::size_t samples = 0;  // valid
  // The model's white noise: 3·sqrt(mean of σ_i²) over the samples, σ_i the noise the
  // sample was drawn with (its star count's); what nea_white estimates.
  analysis::Axes white_3sigma;
  analysis::Axes white_drawn_3sigma;  // the white noise actually drawn
  analysis::Axes fov_3sigma;          // the field-of-view-period sines
  analysis::Axes slow_3sigma;         // the slow sines
  analysis::Axes thermal_3sigma;      // the orbit-period thermal term
  analysis::Axes gauss_markov_3sigma;
  analysis::Axes total_3sigma;  // of the whole error
};

// The truth of one orbit (the scenario's numbering, by each read's time since the node).
struct OrbitTruth {
  std::uint32_t orbit = 0;
  double from = 0, to = 0;  // unix seconds: the first and last read of the orbit in the data
  std::vector<OrbitUnitTruth> units;
  // Of units 0 and 1, at the reads where both are valid: the 3σ of e_A − M·e_B, the
  // relative attitude's error in unit A's axes (METHODS §7 step 5), and of the angle
  // between the boresights at unit A's exposures (as Truth's angle_error_3sigma), at
  // its dual samples. The white noise counts by its model (its σ at each sample, as
  // white_3sigma), every other term as drawn.
  analysis::Axes relative_3sigma;
  double angle_error_3sigma_arcsec = 0;
  // The amplitude of the orbit-period term the units' thermal errors put into the
  // inter-boresight angle, by a least-squares fit of a + b cos u + c sin u to the angle
  // with only those errors at the orbit's dual samples: what METHODS §4 step 7 finds.
  double orbit_amplitude_arcsec = 0;
};

struct Truth {
  std::vector<UnitTruth> units;
  std::vector<OrbitTruth> orbits;  // in time order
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

// How fast a unit's boresight sweeps the sky at the scenario's body rate, |ω × b|, in
// degrees per second: what turns a field-of-view error's angular period into time.
double boresight_sky_rate_deg_s(const Scenario& scenario, const TrackerSpec& unit);

// PuJiang-1 as ICD §5 describes it: a 95 min sun-synchronous orbit, Earth pointing with
// slow platform motion, APS (330 ms) and CCD (247 ms) trackers 25.91° apart, noise
// scaled with star count, field-of-view-period errors, an orbit-period thermal term on
// the CCD and a short invalid span per orbit.
Scenario pujiang1_scenario(double orbits, std::uint64_t seed);

}  // namespace staracc::sim
