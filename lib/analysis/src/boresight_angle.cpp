// SPDX-License-Identifier: Apache-2.0
#include "staracc/analysis/boresight_angle.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>

#include "staracc/analysis/spline.hpp"
#include "staracc/attitude/rotation.hpp"

namespace staracc::analysis {
namespace {

using attitude::Quaternion;

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

// α = atan2(|v_A × v_B|, v_A · v_B) in degrees: paper eq. 10 without acos's loss of
// digits at small differences (METHODS §4 step 2).
double included_angle_deg(const Quaternion& a, const Quaternion& b) {
  const Eigen::Vector3d va = attitude::boresight(a);
  const Eigen::Vector3d vb = attitude::boresight(b);
  return std::atan2(va.cross(vb).norm(), va.dot(vb)) * kDegPerRad;
}

struct AngleStats {
  double mean_deg = 0, sigma3_arcsec = 0;
  Bounds bounds;  // of sigma3_arcsec
};

AngleStats angle_stats(std::span<const double> alpha_deg) {
  const double sigma3 = 3.0 * sample_sigma(alpha_deg) * kArcsecPerDeg;
  return {mean(alpha_deg), sigma3,
          three_sigma_bounds(sigma3, variance_effective_samples(alpha_deg))};
}

// Unit B's attitude at time t by SLERP between the neighbouring dual samples of
// unit B, where unit B has no 2 s series. Neighbours further apart than max_gap_s are
// a gap and give nothing.
class DualSlerp {
 public:
  DualSlerp(std::vector<std::pair<double, Quaternion>> b, double max_gap_s)
      : b_(std::move(b)), max_gap_s_(max_gap_s) {
    std::sort(b_.begin(), b_.end(), [](const auto& l, const auto& r) { return l.first < r.first; });
  }

  std::optional<Quaternion> at(double t) const {
    auto it = std::upper_bound(b_.begin(), b_.end(), t,
                               [](double v, const auto& e) { return v < e.first; });
    if (it == b_.begin() || it == b_.end()) return std::nullopt;
    const auto& hi = *it;
    const auto& lo = *(it - 1);
    const double span = hi.first - lo.first;
    if (span <= 0 || span > max_gap_s_) return std::nullopt;
    return attitude::slerp(lo.second, hi.second, (t - lo.first) / span);
  }

 private:
  std::vector<std::pair<double, Quaternion>> b_;
  double max_gap_s_;
};

// The mounting temperature of a unit near time t: the nearest aux sample carrying one,
// within `match_s`.
std::optional<double> temperature_near(std::span<const telemetry::AuxSample> aux, double t,
                                       double match_s) {
  auto it = std::lower_bound(aux.begin(), aux.end(), t,
                             [](const telemetry::AuxSample& s, double v) { return s.time < v; });
  std::optional<double> best;
  double best_dt = match_s;
  auto consider = [&](auto i) {
    if (!i->mount_temp_c) return;
    const double dt = std::abs(i->time - t);
    if (dt <= best_dt) {
      best_dt = dt;
      best = i->mount_temp_c;
    }
  };
  // Look a few samples either side: some may lack a temperature.
  for (auto i = it; i != aux.end() && i->time - t <= match_s; ++i) consider(i);
  for (auto i = it; i != aux.begin();) {
    --i;
    if (t - i->time > match_s) break;
    consider(i);
  }
  return best;
}

TemperatureCorrelation correlate(std::span<const double> alpha, std::span<const double> times,
                                 std::span<const telemetry::AuxSample> aux, double match_s) {
  TemperatureCorrelation c;
  // The nearest-sample search needs time order; sort a copy only when it is not so.
  const auto by_time = [](const telemetry::AuxSample& l, const telemetry::AuxSample& r) {
    return l.time < r.time;
  };
  std::vector<telemetry::AuxSample> copy;
  std::span<const telemetry::AuxSample> sorted = aux;
  if (!std::is_sorted(aux.begin(), aux.end(), by_time)) {
    copy.assign(aux.begin(), aux.end());
    std::stable_sort(copy.begin(), copy.end(), by_time);
    sorted = copy;
  }
  std::vector<double> a, temp;
  for (std::size_t j = 0; j < alpha.size(); ++j) {
    if (auto tc = temperature_near(sorted, times[j], match_s)) {
      a.push_back(alpha[j]);
      temp.push_back(*tc);
    }
  }
  c.samples = a.size();
  if (a.size() < 3) {
    c.outcome.reason = "insufficient data: " + std::to_string(a.size()) +
                       " samples of the angle with a mounting temperature (needs 3)";
    return c;
  }
  const double ma = mean(a), mt = mean(temp);
  double saa = 0, stt = 0, sat = 0;
  for (std::size_t j = 0; j < a.size(); ++j) {
    saa += (a[j] - ma) * (a[j] - ma);
    stt += (temp[j] - mt) * (temp[j] - mt);
    sat += (a[j] - ma) * (temp[j] - mt);
  }
  if (saa <= 0 || stt <= 0) {
    c.outcome.reason = "insufficient data: the angle or the temperature does not vary";
    return c;
  }
  c.r = sat / std::sqrt(saa * stt);
  c.outcome.ok = true;
  return c;
}

// The arc of argument of latitude that the samples cover, degrees: 360 less the
// largest gap between neighbours on the circle.
double covered_arc_deg(std::vector<double> u_deg) {
  if (u_deg.size() < 2) return 0;
  for (double& u : u_deg) u = std::fmod(std::fmod(u, 360.0) + 360.0, 360.0);
  std::sort(u_deg.begin(), u_deg.end());
  double largest_gap = 360.0 - (u_deg.back() - u_deg.front());
  for (std::size_t i = 1; i < u_deg.size(); ++i) {
    largest_gap = std::max(largest_gap, u_deg[i] - u_deg[i - 1]);
  }
  return 360.0 - largest_gap;
}

}  // namespace

double misalignment_arcsec(double omega_deg_s, double dt_s) {
  return omega_deg_s * kArcsecPerDeg * dt_s;
}

PaperCorrection paper_correction(double angle_3sigma_arcsec, double e_rms_arcsec) {
  // Linear subtraction of an rms from a 3σ, as the paper does; kept to compare only.
  const double combined = angle_3sigma_arcsec - e_rms_arcsec;
  return {combined, combined / std::numbers::sqrt2};
}

std::optional<double> boresight_sky_rate(const PreparedSeries& series) {
  double angle = 0, duration = 0;
  for (const Segment& seg : series.segments) {
    if (seg.size() < 2) continue;
    Eigen::Vector3d prev = attitude::boresight(seg.q.front());
    for (std::size_t i = 1; i < seg.size(); ++i) {
      const Eigen::Vector3d v = attitude::boresight(seg.q[i]);
      angle += std::atan2(prev.cross(v).norm(), prev.dot(v));
      prev = v;
    }
    duration += seg.duration();
  }
  if (duration <= 0) return std::nullopt;
  return angle / duration;
}

namespace {

// Step 1: the samples with both units valid and both quaternions usable; the others
// are counted in `r`.
std::vector<const telemetry::DualSample*> usable_samples(const AngleInputs& in,
                                                         const AngleOptions& options,
                                                         AngleResult& r) {
  std::vector<const telemetry::DualSample*> used;
  for (const telemetry::DualSample& d : in.dual) {
    if (!d.valid_a || !d.valid_b) {
      ++r.invalid;
    } else if (!is_usable_quaternion(d.q_a, options.norm_tolerance) ||
               !is_usable_quaternion(d.q_b, options.norm_tolerance) || !std::isfinite(d.time_a) ||
               !std::isfinite(d.time_b)) {
      ++r.bad_quaternion;
    } else {
      used.push_back(&d);
    }
  }
  return used;
}

// Step 4's ω: from the units' own 2 s series, else the mission constant.
void sky_rate(const AngleInputs& in, const AngleOptions& options, AngleResult& r) {
  std::vector<double> rates;
  for (const PreparedSeries* s : {in.series_a, in.series_b}) {
    if (s == nullptr) continue;
    if (auto w = boresight_sky_rate(*s)) rates.push_back(*w * kDegPerRad);
  }
  if (rates.empty()) {
    r.omega_deg_s = options.default_sky_rate_deg_s;
    r.omega_source = "mission constant";
  } else {
    r.omega_deg_s = mean(rates);
    r.omega_source = "measured";
  }
}

// Step 4: the exposure time differences and the misalignment they cause at ω.
void exposure_misalignment(const std::vector<double>& dt, AngleResult& r) {
  r.dt_rms_s = rms(dt);
  r.dt_max_s = 0;
  for (double v : dt) r.dt_max_s = std::max(r.dt_max_s, std::abs(v));
  r.e_rms_arcsec = misalignment_arcsec(r.omega_deg_s, r.dt_rms_s);
  r.e_max_arcsec = misalignment_arcsec(r.omega_deg_s, r.dt_max_s);
}

// The angle α of each sample a step uses, with its argument of latitude u and the
// time its mounting temperatures are looked up at.
struct AngleSeries {
  std::vector<double> alpha_deg, u_deg, time;

  void add(double alpha, double u, double t) {
    alpha_deg.push_back(alpha);
    u_deg.push_back(u);
    time.push_back(t);
  }
  std::size_t size() const { return alpha_deg.size(); }
};

// A sample of unit A that unit B is to be brought to (METHODS §4 step 6).
struct SampleOfA {
  double t_a = 0;
  Quaternion q_a;
  double u_deg = 0;
  double time = 0;  // the OBC time; t_A for a formed sample
};

using UnitBAt = std::function<std::optional<Quaternion>(double)>;

// Step 6: unit B brought to each t_A, so the misalignment is removed, not subtracted.
// Each sample's aligned α − nominal goes to `points` (NaN where it has none).
AlignedAngle aligned_angle(const std::vector<SampleOfA>& samples, const UnitBAt& unit_b_at,
                           const AngleOptions& options, AngleSeries& angles,
                           std::vector<double>& points) {
  AlignedAngle al;
  points.reserve(samples.size());
  for (const SampleOfA& s : samples) {
    const auto qb = unit_b_at(s.t_a);
    if (!qb) {
      ++al.left_out;
      points.push_back(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    const double alpha = included_angle_deg(s.q_a, *qb);
    angles.add(alpha, s.u_deg, s.time);
    points.push_back((alpha - options.nominal_angle_deg) * kArcsecPerDeg);
  }
  al.samples = angles.size();
  if (angles.size() < 2) {
    al.outcome.reason = "insufficient data: " + std::to_string(angles.size()) +
                        " samples whose unit A time lies in unit B's attitude series";
    return al;
  }
  const AngleStats s = angle_stats(angles.alpha_deg);
  al.mean_deg = s.mean_deg;
  al.bias_arcsec = (s.mean_deg - options.nominal_angle_deg) * kArcsecPerDeg;
  al.angle_3sigma_arcsec = s.sigma3_arcsec;
  al.angle_3sigma_bounds = s.bounds;
  al.per_unit = s.sigma3_arcsec / std::numbers::sqrt2;
  al.outcome.ok = true;
  return al;
}

// Unit B at a time from its 2 s series (spline) when it has one, else by SLERP between
// the dual samples' B quaternions.
UnitBAt unit_b_interpolator(const AngleInputs& in,
                            const std::vector<const telemetry::DualSample*>& used,
                            const AngleOptions& options, std::string& method) {
  if (in.series_b != nullptr && !in.series_b->segments.empty()) {
    method = "spline";
    // The natural spline of unit B's prepared segment holding t (METHODS §4 step 6).
    auto spline = std::make_shared<SeriesSplines>(*in.series_b, options.aligned_min_segment);
    return [spline](double t) { return spline->at(t); };
  }
  method = "slerp";
  std::vector<std::pair<double, Quaternion>> b;
  b.reserve(used.size());
  for (const telemetry::DualSample* d : used)
    b.emplace_back(d->time_b, attitude::normalized(d->q_b));
  auto slerp = std::make_shared<DualSlerp>(std::move(b), options.slerp_max_gap_s);
  return [slerp](double t) { return slerp->at(t); };
}

// Step 7: the orbit-period term, α = a + b cos u + c sin u, by QR least squares. An
// interval covering less than half an orbit cannot separate b and c from a.
OrbitTerm orbit_period_term(const AngleSeries& angles) {
  OrbitTerm term;
  const double arc = covered_arc_deg(angles.u_deg);
  if (angles.size() < 4 || arc < 180.0) {
    term.outcome.reason = "insufficient data: the samples cover " +
                          std::to_string(static_cast<int>(arc)) +
                          " deg of argument of latitude (the orbit fit needs 180)";
    return term;
  }
  // The mean is removed first so that the fit sees arcseconds, not 25.91°.
  const double mean_deg = mean(angles.alpha_deg);
  const auto n = static_cast<Eigen::Index>(angles.size());
  Eigen::MatrixXd design(n, 3);
  Eigen::VectorXd rhs(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const auto k = static_cast<std::size_t>(j);
    const double ur = angles.u_deg[k] / kDegPerRad;
    design(j, 0) = 1.0;
    design(j, 1) = std::cos(ur);
    design(j, 2) = std::sin(ur);
    rhs(j) = (angles.alpha_deg[k] - mean_deg) * kArcsecPerDeg;
  }
  const Eigen::Vector3d coef = design.colPivHouseholderQr().solve(rhs);
  term.amplitude_arcsec = std::hypot(coef(1), coef(2));
  term.outcome.ok = true;

  // Its significance and interval: the residuals' variance, inflated for their
  // correlation, gives the covariance of (b, c).
  const Eigen::VectorXd residuals = rhs - design * coef;
  const std::vector<double> e(residuals.data(), residuals.data() + n);
  const double n_eff = mean_effective_samples(e);
  const double variance =
      residuals.squaredNorm() / static_cast<double>(std::max<Eigen::Index>(1, n - 3));
  const Eigen::Matrix3d cov =
      (design.transpose() * design).inverse() * variance * (static_cast<double>(n) / n_eff);
  const Eigen::Matrix2d cbc = cov.bottomRightCorner<2, 2>();
  const Eigen::Vector2d bc(coef(1), coef(2));
  const double wald = bc.dot(cbc.ldlt().solve(bc));
  term.p_value = std::exp(-wald / 2);  // the χ²(2) survival function
  term.detected = term.p_value < 0.05;
  const double a = term.amplitude_arcsec;
  const double sd = a > 0 ? std::sqrt(std::max(0.0, bc.dot(cbc * bc)) / (a * a))
                          : std::sqrt(std::max(0.0, cbc.trace() / 2));
  term.bounds = {std::max(0.0, a - kZ95 * sd), a + kZ95 * sd, n_eff};
  return term;
}

// Step 7 on the aligned α where it was made, else on the raw α; the mounting
// temperatures are correlated with the same α.
void orbit_terms(const AngleInputs& in, const AngleOptions& options, const AngleSeries& raw,
                 const AngleSeries& aligned, AngleResult& r) {
  if (r.raw.ok) {
    r.orbit_raw = orbit_period_term(raw);
  } else {
    r.orbit_raw.outcome = r.raw;
  }
  r.orbit_from_aligned = r.aligned.outcome.ok;
  const AngleSeries& used = r.orbit_from_aligned ? aligned : raw;
  r.orbit = r.orbit_from_aligned ? orbit_period_term(aligned) : r.orbit_raw;
  r.temperature_a = correlate(used.alpha_deg, used.time, in.aux_a, options.temperature_match_s);
  r.temperature_b = correlate(used.alpha_deg, used.time, in.aux_b, options.temperature_match_s);
}

// METHODS §4 from the OBC dual-unit samples, steps 1–7.
AngleResult angle_of_dual_samples(const AngleInputs& in, const AngleOptions& options) {
  AngleResult r;
  r.input = in.dual.size();
  const std::vector<const telemetry::DualSample*> used = usable_samples(in, options, r);
  r.samples = used.size();
  if (used.size() < 2) {
    r.outcome.reason = "insufficient data: " + std::to_string(used.size()) +
                       " dual-unit samples with both units valid (needs 2)";
    r.raw = r.outcome;
    return r;
  }

  // Steps 2–3: the included angle of each sample, and its statistics.
  AngleSeries raw;
  std::vector<double> dt;
  std::vector<SampleOfA> at_a;
  for (const telemetry::DualSample* d : used) {
    const Quaternion qa = attitude::normalized(d->q_a);
    raw.add(included_angle_deg(qa, attitude::normalized(d->q_b)), d->arg_lat_deg, d->time);
    dt.push_back(d->time_b - d->time_a);
    at_a.push_back({d->time_a, qa, d->arg_lat_deg, d->time});
  }
  const AngleStats stats = angle_stats(raw.alpha_deg);
  r.mean_deg = stats.mean_deg;
  r.bias_arcsec = (stats.mean_deg - options.nominal_angle_deg) * kArcsecPerDeg;
  r.angle_3sigma_arcsec = stats.sigma3_arcsec;
  r.angle_3sigma_bounds = stats.bounds;
  r.raw.ok = true;

  sky_rate(in, options, r);  // step 4
  exposure_misalignment(dt, r);
  r.paper = paper_correction(r.angle_3sigma_arcsec, r.e_rms_arcsec);  // step 5
  std::string method;
  const UnitBAt unit_b_at = unit_b_interpolator(in, used, options, method);
  AngleSeries aligned;
  r.aligned = aligned_angle(at_a, unit_b_at, options, aligned, r.points.aligned_arcsec);  // step 6
  r.aligned.method = method;
  r.points.time = raw.time;
  r.points.arg_lat_deg = raw.u_deg;
  for (const double alpha : raw.alpha_deg) {
    r.points.raw_arcsec.push_back((alpha - options.nominal_angle_deg) * kArcsecPerDeg);
  }
  orbit_terms(in, options, raw, aligned, r);  // step 7
  r.outcome.ok = true;
  return r;
}

// METHODS §4, first paragraph: no dual-unit samples, so one is formed per prepared
// sample of unit A (the OBC time is t_A), with unit B from its own series (step 6).
AngleResult angle_of_unit_a_series(const AngleInputs& in, const AngleOptions& options) {
  AngleResult r;
  r.source = PairSource::kUnitASeries;
  r.raw.reason =
      "no dual-unit samples: the mission has none, so the samples are formed from unit A's "
      "2 s series and only the aligned figures apply";
  std::vector<SampleOfA> at_a;
  if (in.series_a != nullptr) {
    for (const Segment& seg : in.series_a->segments) {
      for (std::size_t i = 0; i < seg.size(); ++i) {
        const double orbits = (seg.t[i] - options.node_unix) / options.orbit_period_s;
        const double u = 360.0 * (orbits - std::floor(orbits));
        at_a.push_back({seg.t[i], seg.q[i], u, seg.t[i]});
      }
    }
  }
  r.input = r.samples = at_a.size();
  if (at_a.size() < 2) {
    r.outcome.reason = "insufficient data: " + std::to_string(at_a.size()) +
                       " prepared samples of unit A to form the pair's samples from (needs 2)";
    return r;
  }
  sky_rate(in, options, r);  // step 4's ω; a formed sample has no Δt
  std::optional<SeriesSplines> spline;
  if (in.series_b != nullptr) spline.emplace(*in.series_b, options.aligned_min_segment);
  const UnitBAt unit_b_at = [&spline](double t) -> std::optional<Quaternion> {
    if (!spline) return std::nullopt;
    return spline->at(t);
  };
  AngleSeries aligned;
  r.aligned = aligned_angle(at_a, unit_b_at, options, aligned, r.points.aligned_arcsec);
  r.aligned.method = "spline";
  for (const SampleOfA& s : at_a) {
    r.points.time.push_back(s.time);
    r.points.arg_lat_deg.push_back(s.u_deg);
  }
  r.points.raw_arcsec.assign(at_a.size(), std::numeric_limits<double>::quiet_NaN());
  orbit_terms(in, options, {}, aligned, r);
  r.outcome.ok = true;
  return r;
}

}  // namespace

AngleResult inter_boresight_angle(const AngleInputs& in, const AngleOptions& options) {
  return options.form_from_series ? angle_of_unit_a_series(in, options)
                                  : angle_of_dual_samples(in, options);
}

}  // namespace staracc::analysis
