// SPDX-License-Identifier: Apache-2.0
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

#include "staracc/attitude/rotation.hpp"
#include "staracc/sim/scenario.hpp"

namespace staracc::sim {
namespace {

using analysis::kArcsecPerRad;
using attitude::Quaternion;
constexpr double kTwoPi = 2 * std::numbers::pi;

Eigen::Vector3d arcsec_vector(double x, double y, double z) {
  return Eigen::Vector3d(x, y, z) / kArcsecPerRad;
}

// Seconds since the ascending node of first_orbit, at t seconds from the start.
double since_node(const Scenario& sc, double t) {
  return sc.start_time - sc.node_epoch + sc.node_offset_s + t;
}

// Every motion and every systematic error below is a function of the time since the
// node of first_orbit, not since the start: two data sets one after the other (a day,
// then the next) join as one mission would, with the same attitude at the seam and the
// same exposure times, so that an overlap is the same samples twice.

// The body's departure from Earth pointing at t seconds from the start, as a rotation
// vector in body axes, rad: the slow wobble, and the pitch swing of a rate that varies
// over the orbit. Pitch θ = s·sin(2πu/P), u the time since the node, about the orbit
// normal (−y) has the rate s·(2π/P)·cos(2πu/P): a swing of ± s times the orbit rate.
Eigen::Vector3d departure(const Scenario& sc, double t) {
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  if (sc.wobble_arcsec > 0) {
    const double p = kTwoPi * since_node(sc, t) / sc.wobble_period_s;
    d = arcsec_vector(sc.wobble_arcsec * std::sin(p), sc.wobble_arcsec * std::sin(0.7 * p + 1.0),
                      sc.wobble_arcsec * std::sin(1.3 * p + 2.0));
  }
  if (sc.pitch_rate_swing > 0)
    d.y() -= sc.pitch_rate_swing * std::sin(kTwoPi * since_node(sc, t) / sc.orbit_period_s);
  return d;
}

// The body attitude at t seconds from the start: body_at_start at the node, turned at
// a constant rate since, and the departure.
Quaternion body_attitude(const Scenario& sc, double t) {
  const Eigen::Vector3d rate(sc.body_rate_rad_s[0], sc.body_rate_rad_s[1], sc.body_rate_rad_s[2]);
  // The turn of whole orbits is left out: the same attitude, and no loss of digits a
  // year after the node.
  double since = since_node(sc, t);
  if (const double norm = rate.norm(); norm > 0) since = std::fmod(since, kTwoPi / norm);
  Quaternion q = sc.body_at_start * attitude::from_rotation_vector(rate * since);
  if (sc.wobble_arcsec > 0 || sc.pitch_rate_swing > 0)
    q = q * attitude::from_rotation_vector(departure(sc, t));
  return q;
}

// Latest exposure mid-time at or before the read at time t from the start (ICD §4.1);
// the unit exposes at its phase since the node.
double exposure_time(const Scenario& sc, const TrackerSpec& u, double t) {
  if (u.exposure_period_s <= 0) return t;
  const double since = std::fmod(since_node(sc, t) - u.exposure_phase_s, u.exposure_period_s);
  return t - (since < 0 ? since + u.exposure_period_s : since);
}

bool in_invalid_span(const TrackerSpec& u, double t) {
  for (const Span& s : u.invalid) {
    if (t >= s.from_s && t < s.to_s) return true;
  }
  return false;
}

struct Measurement {
  double time_s = 0;  // from the start
  Quaternion q;
  Eigen::Vector3d noise;  // rad, sensor axes
  bool valid = true;
  int stars = 0;
};

// The systematic (non-white) sensor error of unit u at time t: field-of-view-period
// sines, and on the thermal axis an orbit-period sine in the argument of latitude.
Eigen::Vector3d systematic_error(const Scenario& sc, const TrackerSpec& u, double t) {
  const double from_node = since_node(sc, t);
  const double p = kTwoPi * from_node / u.fov_error_period_s;
  Eigen::Vector3d e =
      arcsec_vector(u.fov_error_arcsec.x * std::sin(p), u.fov_error_arcsec.y * std::sin(p + 0.9),
                    u.fov_error_arcsec.z * std::sin(p + 1.7));
  if (u.slow_error_arcsec.x != 0 || u.slow_error_arcsec.y != 0 || u.slow_error_arcsec.z != 0) {
    // A period of its own per axis, so that the axes' errors are uncorrelated over a
    // day, as METHODS §7's split assumes of a unit.
    const double ps = kTwoPi * from_node / u.slow_error_period_s;
    e += arcsec_vector(u.slow_error_arcsec.x * std::sin(ps + 0.3),
                       u.slow_error_arcsec.y * std::sin(1.37 * ps + 1.1),
                       u.slow_error_arcsec.z * std::sin(0.71 * ps + 2.3));
  }
  if (u.thermal_error_arcsec != 0) {
    const double arg_lat = kTwoPi * since_node(sc, t) / sc.orbit_period_s;
    const Eigen::Vector3d axis(u.thermal_axis[0], u.thermal_axis[1], u.thermal_axis[2]);
    e += axis * (u.thermal_error_arcsec * std::sin(arg_lat) / kArcsecPerRad);
  }
  return e;
}

// Unit u's attitude at t with its whole error (a rotation vector in sensor axes).
Quaternion attitude_with_error(const Scenario& sc, const TrackerSpec& u, double t,
                               const Eigen::Vector3d& error) {
  return body_attitude(sc, t) * u.mount * attitude::from_rotation_vector(error);
}

Quaternion sensor_attitude(const Scenario& sc, const TrackerSpec& u, double t,
                           const Eigen::Vector3d& noise) {
  return attitude_with_error(sc, u, t, systematic_error(sc, u, t) + noise);
}

double boresight_angle_deg(const Quaternion& a, const Quaternion& b) {
  const Eigen::Vector3d va = attitude::boresight(a), vb = attitude::boresight(b);
  return std::atan2(va.cross(vb).norm(), va.dot(vb)) * 180.0 / std::numbers::pi;
}

double sigma3(const std::vector<double>& v) {
  return v.size() < 2 ? 0.0 : 3.0 * analysis::sample_sigma(v);
}

// The random draws, in the order the simulation makes them: one generator and one
// distribution of each kind for the whole run (a normal distribution keeps its
// second value between calls), so a seed gives the same day however it is split.
struct Draws {
  explicit Draws(std::uint64_t seed) : rng(seed) {}
  std::mt19937_64 rng;
  std::normal_distribution<double> gauss{0.0, 1.0};
  std::uniform_int_distribution<int> coin{0, 2};
  double normal() { return gauss(rng); }
  int one_of_three() { return coin(rng); }
};

// Unit u's reads: its attitude, aux and orbit-angle samples into `out`, with the truth
// of its noise; the measurements, for the dual samples.
std::vector<Measurement> simulate_unit(const Scenario& sc, std::size_t u, std::size_t reads,
                                       Draws& draws, SimulatedData& out) {
  const TrackerSpec& spec = sc.trackers[u];
  analysis::UnitInput unit;
  unit.name = spec.name;
  std::vector<telemetry::OrbitAngles> angles;
  std::vector<Measurement> meas;
  std::vector<double> drawn_x, drawn_y, drawn_z, error_x, error_y, error_z;
  const double star_phase = 0.37 * static_cast<double>(u + 1);
  for (std::size_t k = 0; k < reads; ++k) {
    const double t_read = static_cast<double>(k) * sc.read_period_s;
    const double t_exp = exposure_time(sc, spec, t_read);
    // Attitude stars: a slow 15 min swing plus a star more or less at random.
    const double swing =
        spec.star_swing * std::sin(kTwoPi * since_node(sc, t_read) / 900.0 + star_phase);
    const int stars = std::max(3, static_cast<int>(std::lround(spec.mean_attitude_stars + swing)) +
                                      draws.one_of_three() - 1);
    const bool stepped =
        spec.noise_step_orbit && static_cast<double>(sc.first_orbit) +
                                         std::floor(since_node(sc, t_read) / sc.orbit_period_s) >=
                                     static_cast<double>(*spec.noise_step_orbit);
    const double step = stepped ? spec.noise_step_factor : 1.0;
    const double scale = step * (spec.noise_scales_with_stars
                                     ? std::sqrt(spec.reference_stars / static_cast<double>(stars))
                                     : 1.0);
    // Drawn z, y, x: the order GCC gave the three draws when they were the unsequenced
    // arguments of one call (clang gave x, y, z, so the same seed simulated another
    // day). Sequenced now, in GCC's order, so every seed's day is as before.
    const double nz = spec.noise_arcsec.z * scale * draws.normal();
    const double ny = spec.noise_arcsec.y * scale * draws.normal();
    const double nx = spec.noise_arcsec.x * scale * draws.normal();
    const Eigen::Vector3d noise = arcsec_vector(nx, ny, nz);
    const Eigen::Vector3d error = systematic_error(sc, spec, t_exp) + noise;
    Measurement m{t_exp, attitude_with_error(sc, spec, t_exp, error), noise,
                  !in_invalid_span(spec, t_read), stars};
    drawn_x.push_back(noise.x() * kArcsecPerRad);
    drawn_y.push_back(noise.y() * kArcsecPerRad);
    drawn_z.push_back(noise.z() * kArcsecPerRad);
    if (m.valid) {
      const Eigen::Vector3d e = error * kArcsecPerRad;
      error_x.push_back(e.x());
      error_y.push_back(e.y());
      error_z.push_back(e.z());
    }

    telemetry::AttitudeSample s;
    s.time = sc.start_time + m.time_s;
    s.q = m.q;
    s.valid = m.valid;
    s.mode = static_cast<std::uint8_t>(telemetry::Mode::kTracking);
    unit.attitude.push_back(s);

    const double arg_lat = kTwoPi * since_node(sc, t_read) / sc.orbit_period_s;
    telemetry::AuxSample a;
    a.time = sc.start_time + t_read;
    a.stars = telemetry::StarCounts{stars + 1 + draws.one_of_three(), stars + 3, stars};
    a.mount_temp_c = spec.mount_temp_mean_c + spec.mount_temp_swing_c * std::sin(arg_lat);
    a.detector_temp_c = *a.mount_temp_c + 2.0;
    a.gray_dn = 800.0 + 20.0 * draws.normal();
    a.integration_ms = spec.exposure_period_s * 1000.0;
    unit.aux.push_back(a);
    const Eigen::Vector3d w = departure(sc, t_read) * (180.0 / std::numbers::pi);
    angles.push_back({sc.start_time + t_read, w.x(), w.y(), w.z(), m.valid});
    meas.push_back(m);
  }
  UnitTruth truth;
  truth.name = spec.name;
  truth.noise_3sigma_arcsec = {sigma3(drawn_x), sigma3(drawn_y), sigma3(drawn_z)};
  truth.noise_sigma_at_reference_arcsec = spec.noise_arcsec;
  truth.fov_error_amplitude_arcsec = spec.fov_error_arcsec;
  truth.slow_error_amplitude_arcsec = spec.slow_error_arcsec;
  truth.slow_error_period_s = spec.slow_error_period_s;
  truth.error_3sigma_arcsec = {sigma3(error_x), sigma3(error_y), sigma3(error_z)};
  truth.thermal_error_arcsec = spec.thermal_error_arcsec;
  truth.exposure_period_s = spec.exposure_period_s;
  out.truth.units.push_back(truth);
  out.units.push_back(std::move(unit));
  out.orbit_angles.push_back(std::move(angles));
  return meas;
}

// The on-board computer's samples of units 0 and 1 together, every dual_every_reads
// reads, and the truth of their included angle: unit B with its own errors but
// exposed at unit A's moment.
void simulate_dual(const Scenario& sc, const std::vector<Measurement>& meas_a,
                   const std::vector<Measurement>& meas_b, SimulatedData& out) {
  const TrackerSpec& a = sc.trackers[0];
  const TrackerSpec& b = sc.trackers[1];
  std::vector<double> same_moment;
  for (std::size_t k = 0; k < meas_a.size(); k += sc.dual_every_reads) {
    const double t_read = static_cast<double>(k) * sc.read_period_s;
    const Measurement& ma = meas_a[k];
    const Measurement& mb = meas_b[k];
    telemetry::DualSample d;
    d.time = sc.start_time + t_read;
    const double node = since_node(sc, t_read);
    d.orbit = sc.first_orbit + static_cast<std::uint32_t>(std::floor(node / sc.orbit_period_s));
    d.arg_lat_deg = 360.0 * std::fmod(node / sc.orbit_period_s, 1.0);
    d.time_a = sc.start_time + ma.time_s;
    d.q_a = ma.q;
    d.valid_a = ma.valid;
    d.time_b = sc.start_time + mb.time_s;
    d.q_b = mb.q;
    d.valid_b = mb.valid;
    out.dual.push_back(d);
    if (ma.valid && mb.valid) {
      const Quaternion b_at_a = sensor_attitude(sc, b, ma.time_s, mb.noise);
      same_moment.push_back(boresight_angle_deg(ma.q, b_at_a) * analysis::kArcsecPerDeg);
    }
  }
  out.truth.angle_error_3sigma_arcsec = sigma3(same_moment);
  out.truth.inter_boresight_deg =
      boresight_angle_deg(body_attitude(sc, 0) * a.mount, body_attitude(sc, 0) * b.mount);
}

// Each boresight sweeps the sky at |ω × b| for its direction b in body axes: the
// units' mean, degrees per second.
double sky_rate_deg_s(const Scenario& sc) {
  const Eigen::Vector3d rate(sc.body_rate_rad_s[0], sc.body_rate_rad_s[1], sc.body_rate_rad_s[2]);
  double rate_sum = 0;
  for (const TrackerSpec& u : sc.trackers) {
    rate_sum += rate.cross(attitude::boresight(u.mount)).norm();
  }
  return rate_sum / static_cast<double>(sc.trackers.size()) * 180.0 / std::numbers::pi;
}

}  // namespace

SimulatedData simulate(const Scenario& scenario) {
  // A start before the node epoch numbers its orbits from first_orbit too: the epoch
  // moves back by whole orbits, so the geometry is the same and no count goes negative.
  Scenario sc = scenario;
  if (const double early = sc.node_epoch - (sc.start_time + sc.node_offset_s); early > 0) {
    sc.node_epoch -= std::ceil(early / sc.orbit_period_s) * sc.orbit_period_s;
  }
  SimulatedData out;
  Draws draws(sc.seed);
  const auto reads = static_cast<std::size_t>(std::floor(sc.duration_s / sc.read_period_s)) + 1;
  std::vector<std::vector<Measurement>> meas;
  for (std::size_t u = 0; u < sc.trackers.size(); ++u) {
    meas.push_back(simulate_unit(sc, u, reads, draws, out));
  }
  if (meas.size() >= 2) simulate_dual(sc, meas[0], meas[1], out);
  if (!sc.trackers.empty()) out.truth.sky_rate_deg_s = sky_rate_deg_s(sc);
  out.truth.pitch_rate_swing = sc.pitch_rate_swing;
  return out;
}

}  // namespace staracc::sim
