// SPDX-License-Identifier: Apache-2.0
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <map>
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
  Eigen::Vector3d noise;         // rad, sensor axes: the white noise
  Eigen::Vector3d gauss_markov;  // rad, sensor axes
  Eigen::Vector3d error;         // rad, sensor axes: every term
  Eigen::Vector3d sigma;         // rad, sensor axes: the white noise's σ it was drawn with
  bool valid = true;
  int stars = 0;
};

// A unit's systematic sines as a seed has them: each one's phase and the factor on its
// amplitude, per axis (Scenario::vary_systematics). The defaults are the fixed
// functions of time of a scenario without variation.
struct UnitSystematics {
  std::array<double, 3> fov_phase{0, 0.9, 1.7}, fov_gain{1, 1, 1};
  std::array<double, 3> slow_phase{0.3, 1.1, 2.3}, slow_gain{1, 1, 1};
  double thermal_phase = 0, thermal_gain = 1;
};

// The systematic (non-white) sensor errors of unit u at time t, term by term, rad in
// sensor axes: field-of-view-period sines, slow sines, and on the thermal axis an
// orbit-period sine in the argument of latitude.
struct Terms {
  Eigen::Vector3d fov = Eigen::Vector3d::Zero(), slow = Eigen::Vector3d::Zero(),
                  thermal = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum() const { return fov + slow + thermal; }
};

Terms systematic_terms(const Scenario& sc, const TrackerSpec& u, const UnitSystematics& v,
                       double t) {
  Terms e;
  const double from_node = since_node(sc, t);
  const double p = kTwoPi * from_node / u.fov_error_period_s;
  e.fov = arcsec_vector(v.fov_gain[0] * u.fov_error_arcsec.x * std::sin(p + v.fov_phase[0]),
                        v.fov_gain[1] * u.fov_error_arcsec.y * std::sin(p + v.fov_phase[1]),
                        v.fov_gain[2] * u.fov_error_arcsec.z * std::sin(p + v.fov_phase[2]));
  if (u.slow_error_arcsec.x != 0 || u.slow_error_arcsec.y != 0 || u.slow_error_arcsec.z != 0) {
    // A period of its own per axis, so that the axes' errors are uncorrelated over a
    // day, as METHODS §7's split assumes of a unit.
    const double ps = kTwoPi * from_node / u.slow_error_period_s;
    e.slow = arcsec_vector(
        v.slow_gain[0] * u.slow_error_arcsec.x * std::sin(ps + v.slow_phase[0]),
        v.slow_gain[1] * u.slow_error_arcsec.y * std::sin(1.37 * ps + v.slow_phase[1]),
        v.slow_gain[2] * u.slow_error_arcsec.z * std::sin(0.71 * ps + v.slow_phase[2]));
  }
  if (u.thermal_error_arcsec != 0) {
    const double arg_lat = kTwoPi * from_node / sc.orbit_period_s;
    const Eigen::Vector3d axis(u.thermal_axis[0], u.thermal_axis[1], u.thermal_axis[2]);
    e.thermal = axis * (v.thermal_gain * u.thermal_error_arcsec *
                        std::sin(arg_lat + v.thermal_phase) / kArcsecPerRad);
  }
  return e;
}

// Unit u's attitude at t with its whole error (a rotation vector in sensor axes).
Quaternion attitude_with_error(const Scenario& sc, const TrackerSpec& u, double t,
                               const Eigen::Vector3d& error) {
  return body_attitude(sc, t) * u.mount * attitude::from_rotation_vector(error);
}

// `random`: the unit's white noise and Gauss–Markov error of the read.
Quaternion sensor_attitude(const Scenario& sc, const TrackerSpec& u, const UnitSystematics& v,
                           double t, const Eigen::Vector3d& random) {
  return attitude_with_error(sc, u, t, systematic_terms(sc, u, v, t).sum() + random);
}

double boresight_angle_deg(const Quaternion& a, const Quaternion& b) {
  const Eigen::Vector3d va = attitude::boresight(a), vb = attitude::boresight(b);
  return std::atan2(va.cross(vb).norm(), va.dot(vb)) * 180.0 / std::numbers::pi;
}

double sigma3(const std::vector<double>& v) {
  return v.size() < 2 ? 0.0 : 3.0 * analysis::sample_sigma(v);
}

// Values per sensor axis, for their 3σ.
struct AxisValues {
  std::vector<double> x, y, z;
  void add(const Eigen::Vector3d& rad) {
    x.push_back(rad.x() * kArcsecPerRad);
    y.push_back(rad.y() * kArcsecPerRad);
    z.push_back(rad.z() * kArcsecPerRad);
  }
  analysis::Axes three_sigma() const { return {sigma3(x), sigma3(y), sigma3(z)}; }
};

// What one unit's valid reads of one orbit were made of, term by term.
struct OrbitTerms {
  double first = 0, last = 0;  // unix seconds
  std::size_t samples = 0;
  Eigen::Vector3d white_variance_sum = Eigen::Vector3d::Zero();  // Σ σ_i², arcsec²
  AxisValues white, fov, slow, thermal, gauss_markov, total;

  // A valid read at `time` (unix seconds).
  void add(double time, const Measurement& m, const Terms& terms) {
    if (samples == 0) first = time;
    last = time;
    ++samples;
    white_variance_sum += m.sigma.cwiseProduct(m.sigma) * (kArcsecPerRad * kArcsecPerRad);
    white.add(m.noise);
    fov.add(terms.fov);
    slow.add(terms.slow);
    thermal.add(terms.thermal);
    gauss_markov.add(m.gauss_markov);
    total.add(m.error);
  }
};
using OrbitsOfUnit = std::map<std::uint32_t, OrbitTerms>;

// A unit's Gauss–Markov error (TrackerSpec::gauss_markov_arcsec) per axis, from the
// systematic errors' generator; none where its σ is 0.
class GaussMarkov {
 public:
  GaussMarkov(const TrackerSpec& spec, double step_s, std::mt19937_64& rng)
      : sigma_(arcsec_vector(spec.gauss_markov_arcsec.x, spec.gauss_markov_arcsec.y,
                             spec.gauss_markov_arcsec.z)),
        on_(sigma_.squaredNorm() > 0),
        phi_(on_ ? std::exp(-step_s / spec.gauss_markov_tau_s) : 0) {
    if (on_) value_ = draw(rng);  // from its stationary distribution at the start
  }
  // The next read's: x ← φ·x + √(1 − φ²)·σ·w.
  void step(std::mt19937_64& rng) {
    if (on_) value_ = phi_ * value_ + std::sqrt(1 - phi_ * phi_) * draw(rng);
  }
  const Eigen::Vector3d& value() const { return value_; }  // rad, sensor axes

 private:
  Eigen::Vector3d draw(std::mt19937_64& rng) {
    return Eigen::Vector3d(normal_(rng), normal_(rng), normal_(rng)).cwiseProduct(sigma_);
  }
  Eigen::Vector3d sigma_;
  bool on_;
  double phi_;
  Eigen::Vector3d value_ = Eigen::Vector3d::Zero();
  std::normal_distribution<double> normal_{0.0, 1.0};
};

std::uint32_t orbit_at(const Scenario& sc, double t) {
  return sc.first_orbit +
         static_cast<std::uint32_t>(std::floor(since_node(sc, t) / sc.orbit_period_s));
}

// The systematic errors of each unit for the scenario's seed (Scenario::vary_systematics).
std::vector<UnitSystematics> draw_systematics(const Scenario& sc, std::mt19937_64& rng) {
  std::vector<UnitSystematics> out(sc.trackers.size());
  if (!(sc.vary_systematics > 0)) return out;
  std::uniform_real_distribution<double> phase(0.0, kTwoPi);
  std::uniform_real_distribution<double> gain(1 - sc.vary_systematics, 1 + sc.vary_systematics);
  for (UnitSystematics& v : out) {
    for (std::size_t i = 0; i < 3; ++i) {
      v.fov_phase[i] = phase(rng);
      v.fov_gain[i] = gain(rng);
      v.slow_phase[i] = phase(rng);
      v.slow_gain[i] = gain(rng);
    }
    v.thermal_phase = phase(rng);
    v.thermal_gain = gain(rng);
  }
  return out;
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

// A unit's truth over the whole run: its white noise as drawn, its whole error at its
// valid reads, and what its spec put in.
UnitTruth unit_truth(const TrackerSpec& spec, const AxisValues& drawn, const AxisValues& errors) {
  UnitTruth truth;
  truth.name = spec.name;
  truth.noise_3sigma_arcsec = drawn.three_sigma();
  truth.noise_sigma_at_reference_arcsec = spec.noise_arcsec;
  truth.fov_error_amplitude_arcsec = spec.fov_error_arcsec;
  truth.slow_error_amplitude_arcsec = spec.slow_error_arcsec;
  truth.slow_error_period_s = spec.slow_error_period_s;
  truth.error_3sigma_arcsec = errors.three_sigma();
  truth.thermal_error_arcsec = spec.thermal_error_arcsec;
  truth.exposure_period_s = spec.exposure_period_s;
  return truth;
}

// Unit u's reads: its attitude, aux and orbit-angle samples into `out`, with the truth
// of its noise; the measurements, for the dual samples.
std::vector<Measurement> simulate_unit(const Scenario& sc, std::size_t u, std::size_t reads,
                                       const UnitSystematics& sys, Draws& draws,
                                       std::mt19937_64& sys_rng, OrbitsOfUnit& orbits,
                                       SimulatedData& out) {
  const TrackerSpec& spec = sc.trackers[u];
  GaussMarkov gauss_markov(spec, sc.read_period_s, sys_rng);
  analysis::UnitInput unit;
  unit.name = spec.name;
  std::vector<telemetry::OrbitAngles> angles;
  std::vector<Measurement> meas;
  AxisValues drawn, errors;  // every read's white noise; the valid reads' whole error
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
    if (k > 0) gauss_markov.step(sys_rng);
    const Eigen::Vector3d gm = gauss_markov.value();
    const Terms terms = systematic_terms(sc, spec, sys, t_exp);
    const Eigen::Vector3d error = terms.sum() + gm + noise;
    const Eigen::Vector3d sigma = arcsec_vector(
        spec.noise_arcsec.x * scale, spec.noise_arcsec.y * scale, spec.noise_arcsec.z * scale);
    Measurement m{t_exp,
                  attitude_with_error(sc, spec, t_exp, error),
                  noise,
                  gm,
                  error,
                  sigma,
                  !in_invalid_span(spec, t_read),
                  stars};
    if (m.valid) orbits[orbit_at(sc, t_read)].add(sc.start_time + t_read, m, terms);
    drawn.add(noise);
    if (m.valid) errors.add(error);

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
  out.truth.units.push_back(unit_truth(spec, drawn, errors));
  out.units.push_back(std::move(unit));
  out.orbit_angles.push_back(std::move(angles));
  return meas;
}

// The angle between the boresights of units 0 and 1 at unit A's exposure t (s from the
// start), each with its error `ea`, `eb` (rad, sensor axes), arcsec.
double angle_with_errors_arcsec(const Scenario& sc, double t, const Eigen::Vector3d& ea,
                                const Eigen::Vector3d& eb) {
  return boresight_angle_deg(attitude_with_error(sc, sc.trackers[0], t, ea),
                             attitude_with_error(sc, sc.trackers[1], t, eb)) *
         analysis::kArcsecPerDeg;
}

// The amplitude of a + b cos u + c sin u fitted by least squares to values at arguments
// of latitude u (degrees); 0 for fewer than 3.
double orbit_amplitude(const std::vector<double>& u_deg, const std::vector<double>& value) {
  if (value.size() < 3) return 0;
  Eigen::MatrixXd x(static_cast<Eigen::Index>(value.size()), 3);
  Eigen::VectorXd y(static_cast<Eigen::Index>(value.size()));
  for (std::size_t i = 0; i < value.size(); ++i) {
    const double u = u_deg[i] * std::numbers::pi / 180.0;
    const auto r = static_cast<Eigen::Index>(i);
    x.row(r) << 1.0, std::cos(u), std::sin(u);
    y(r) = value[i];
  }
  const Eigen::Vector3d c = x.colPivHouseholderQr().solve(y);
  return std::hypot(c(1), c(2));
}

// Per orbit, what the pair's figures should find. The white noise counts by its model
// (the σ each sample was drawn with), as the units' white_3sigma does, and every other
// term as it was drawn: the relative attitude's error without its white noise at each
// read both units have valid and the white noise's variance there; the same for the
// same-moment angle at the dual samples; and the thermal terms' orbit-period term.
struct PairOrbit {
  AxisValues relative;
  Eigen::Vector3d relative_white = Eigen::Vector3d::Zero();  // Σ of the variances, arcsec²
  std::size_t relative_reads = 0;
  std::vector<double> same_moment;  // without the white noise, arcsec
  double angle_white = 0;           // Σ of the white noise's variance in the angle, arcsec²
  std::vector<double> thermal_angle, arg_lat_deg;
};

// 3·sqrt(variance of `values` + mean white variance).
double with_white(double values_3sigma, double white_sum, std::size_t n) {
  const double v = values_3sigma / 3;
  return n == 0 ? 0 : 3 * std::sqrt(v * v + white_sum / static_cast<double>(n));
}

// The on-board computer's samples of units 0 and 1 together, every dual_every_reads
// reads, and the truth of their included angle: unit B with its own errors but
// exposed at unit A's moment.
void simulate_dual(const Scenario& sc, const std::vector<UnitSystematics>& sys,
                   const std::vector<Measurement>& meas_a, const std::vector<Measurement>& meas_b,
                   std::map<std::uint32_t, PairOrbit>& pair, SimulatedData& out) {
  const TrackerSpec& a = sc.trackers[0];
  const TrackerSpec& b = sc.trackers[1];
  // B's sensor axes to A's (METHODS §7 step 3): A(mount_A)·A(mount_B)ᵀ.
  const Eigen::Matrix3d m =
      attitude::attitude_matrix(a.mount) * attitude::attitude_matrix(b.mount).transpose();
  const Eigen::Matrix3d m2 = m.cwiseProduct(m);
  for (std::size_t k = 0; k < meas_a.size() && k < meas_b.size(); ++k) {
    const Measurement& ma = meas_a[k];
    const Measurement& mb = meas_b[k];
    if (!ma.valid || !mb.valid) continue;
    PairOrbit& o = pair[orbit_at(sc, static_cast<double>(k) * sc.read_period_s)];
    o.relative.add((ma.error - ma.noise) - m * (mb.error - mb.noise));
    o.relative_white += (ma.sigma.cwiseProduct(ma.sigma) + m2 * mb.sigma.cwiseProduct(mb.sigma)) *
                        (kArcsecPerRad * kArcsecPerRad);
    ++o.relative_reads;
  }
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
      const Quaternion b_at_a =
          sensor_attitude(sc, b, sys[1], ma.time_s, mb.noise + mb.gauss_markov);
      const double angle = boresight_angle_deg(ma.q, b_at_a) * analysis::kArcsecPerDeg;
      same_moment.push_back(angle);
      PairOrbit& o = pair[d.orbit];
      // The angle without the white noise, and the white noise's variance in it through
      // the angle's gradient in each unit's errors (1″ steps: the angle is linear there).
      const Eigen::Vector3d ea = ma.error - ma.noise;
      const Eigen::Vector3d eb = systematic_terms(sc, b, sys[1], ma.time_s).sum() + mb.gauss_markov;
      const double quiet = angle_with_errors_arcsec(sc, ma.time_s, ea, eb);
      o.same_moment.push_back(quiet);
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d h = Eigen::Vector3d::Unit(i) / kArcsecPerRad;
        const double ga = angle_with_errors_arcsec(sc, ma.time_s, ea + h, eb) - quiet;
        const double gb = angle_with_errors_arcsec(sc, ma.time_s, ea, eb + h) - quiet;
        o.angle_white += std::pow(ga * ma.sigma(i) * kArcsecPerRad, 2) +
                         std::pow(gb * mb.sigma(i) * kArcsecPerRad, 2);
      }
      const Eigen::Vector3d none = Eigen::Vector3d::Zero();
      o.thermal_angle.push_back(
          angle_with_errors_arcsec(sc, ma.time_s,
                                   systematic_terms(sc, a, sys[0], ma.time_s).thermal,
                                   systematic_terms(sc, b, sys[1], ma.time_s).thermal) -
          angle_with_errors_arcsec(sc, ma.time_s, none, none));
      o.arg_lat_deg.push_back(d.arg_lat_deg);
    }
  }
  out.truth.angle_error_3sigma_arcsec = sigma3(same_moment);
  out.truth.inter_boresight_deg =
      boresight_angle_deg(body_attitude(sc, 0) * a.mount, body_attitude(sc, 0) * b.mount);
}

// Each unit's and the pair's truth per orbit, in orbit order.
std::vector<OrbitTruth> orbit_truths(const Scenario& sc, const std::vector<OrbitsOfUnit>& units,
                                     const std::map<std::uint32_t, PairOrbit>& pair) {
  std::map<std::uint32_t, OrbitTruth> by_orbit;
  for (std::size_t u = 0; u < units.size(); ++u) {
    for (const auto& [n, o] : units[u]) {
      OrbitTruth& t = by_orbit[n];
      t.orbit = n;
      t.from = t.units.empty() ? o.first : std::min(t.from, o.first);
      t.to = t.units.empty() ? o.last : std::max(t.to, o.last);
      OrbitUnitTruth ut;
      ut.name = sc.trackers[u].name;
      ut.samples = o.samples;
      const Eigen::Vector3d mean_var = o.white_variance_sum / static_cast<double>(o.samples);
      ut.white_3sigma = {3 * std::sqrt(mean_var.x()), 3 * std::sqrt(mean_var.y()),
                         3 * std::sqrt(mean_var.z())};
      ut.white_drawn_3sigma = o.white.three_sigma();
      ut.fov_3sigma = o.fov.three_sigma();
      ut.slow_3sigma = o.slow.three_sigma();
      ut.thermal_3sigma = o.thermal.three_sigma();
      ut.gauss_markov_3sigma = o.gauss_markov.three_sigma();
      ut.total_3sigma = o.total.three_sigma();
      t.units.push_back(std::move(ut));
    }
  }
  for (const auto& [n, p] : pair) {
    auto it = by_orbit.find(n);
    if (it == by_orbit.end()) continue;
    const analysis::Axes r = p.relative.three_sigma();
    it->second.relative_3sigma = {with_white(r.x, p.relative_white.x(), p.relative_reads),
                                  with_white(r.y, p.relative_white.y(), p.relative_reads),
                                  with_white(r.z, p.relative_white.z(), p.relative_reads)};
    it->second.angle_error_3sigma_arcsec =
        with_white(sigma3(p.same_moment), p.angle_white, p.same_moment.size());
    it->second.orbit_amplitude_arcsec = orbit_amplitude(p.arg_lat_deg, p.thermal_angle);
  }
  std::vector<OrbitTruth> out;
  out.reserve(by_orbit.size());
  for (auto& [n, t] : by_orbit) out.push_back(std::move(t));
  return out;
}

}  // namespace

double boresight_sky_rate_deg_s(const Scenario& sc, const TrackerSpec& u) {
  const Eigen::Vector3d rate(sc.body_rate_rad_s[0], sc.body_rate_rad_s[1], sc.body_rate_rad_s[2]);
  return rate.cross(attitude::boresight(u.mount)).norm() * 180.0 / std::numbers::pi;
}

SimulatedData simulate(const Scenario& scenario) {
  // A start before the node epoch numbers its orbits from first_orbit too: the epoch
  // moves back by whole orbits, so the geometry is the same and no count goes negative.
  Scenario sc = scenario;
  if (const double early = sc.node_epoch - (sc.start_time + sc.node_offset_s); early > 0) {
    sc.node_epoch -= std::ceil(early / sc.orbit_period_s) * sc.orbit_period_s;
  }
  SimulatedData out;
  Draws draws(sc.seed);
  // The systematic errors' own generator (Scenario::vary_systematics).
  std::mt19937_64 sys_rng(sc.seed ^ 0x9e3779b97f4a7c15ULL);
  const std::vector<UnitSystematics> sys = draw_systematics(sc, sys_rng);
  const auto reads = static_cast<std::size_t>(std::floor(sc.duration_s / sc.read_period_s)) + 1;
  std::vector<std::vector<Measurement>> meas;
  std::vector<OrbitsOfUnit> orbits(sc.trackers.size());
  for (std::size_t u = 0; u < sc.trackers.size(); ++u) {
    meas.push_back(simulate_unit(sc, u, reads, sys[u], draws, sys_rng, orbits[u], out));
  }
  std::map<std::uint32_t, PairOrbit> pair;
  if (meas.size() >= 2) simulate_dual(sc, sys, meas[0], meas[1], pair, out);
  out.truth.orbits = orbit_truths(sc, orbits, pair);
  // The units' mean.
  for (const TrackerSpec& u : sc.trackers) {
    out.truth.sky_rate_deg_s +=
        boresight_sky_rate_deg_s(sc, u) / static_cast<double>(sc.trackers.size());
  }
  out.truth.pitch_rate_swing = sc.pitch_rate_swing;
  return out;
}

}  // namespace staracc::sim
