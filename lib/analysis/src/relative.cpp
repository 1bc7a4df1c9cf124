// SPDX-License-Identifier: Apache-2.0
#include "staracc/analysis/relative.hpp"

#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "staracc/analysis/spline.hpp"
#include "staracc/attitude/rotation.hpp"

namespace staracc::analysis {
namespace {

using attitude::Quaternion;

// Step 2's runs: consecutive grid times of one A segment inside one B segment, with
// the relative attitude there (step 3) as the quaternion q_B⁻¹ ⊗ q_A, whose attitude
// matrix is R_k = A(q_A)·A(q_B)ᵀ (A(p ⊗ q) = A(q)·A(p)): B's sensor axes to A's.
struct GridPoint {
  double t;
  Quaternion r;
};

std::vector<std::vector<GridPoint>> grid_runs(const PreparedSeries& a, const PreparedSeries& b,
                                              const RelativeOptions& options) {
  std::vector<std::vector<GridPoint>> runs;
  SeriesSplines unit_b(b, options.min_segment);
  for (const Segment& seg : a.segments) {
    if (seg.size() < options.min_segment) continue;
    const QuaternionSpline spline_a(seg.t, seg.q);
    std::vector<GridPoint> run;
    const auto points = static_cast<std::size_t>(seg.duration() / options.grid_period_s) + 1;
    run.reserve(points);
    std::optional<std::size_t> run_b;
    auto close_run = [&] {
      if (run.size() >= 2) {
        runs.push_back(std::move(run));
        run = {};
        run.reserve(points);
      }
      run.clear();
    };
    for (std::size_t k = 0;; ++k) {
      const double t = seg.t.front() + static_cast<double>(k) * options.grid_period_s;
      if (t > seg.t.back()) break;
      const auto in_b = unit_b.segment_holding(t);
      if (!in_b || in_b != run_b) close_run();
      run_b = in_b;
      if (!in_b) continue;
      run.push_back({t, attitude::conjugate(unit_b.at(*in_b, t)) * spline_a(t)});
    }
    close_run();
  }
  return runs;
}

// Step 4: the rotation nearest to Σ R_k.
Eigen::Matrix3d mean_rotation(const Eigen::Matrix3d& sum) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sum, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d& u = svd.matrixU();
  const Eigen::Matrix3d& v = svd.matrixV();
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (u * v.transpose()).determinant();
  return u * d * v.transpose();
}

// Step 9: C = diag(a) + M·diag(b)·Mᵀ on the upper triangle, and a_x + a_y = r(b_x + b_y),
// by least squares.
PerUnitSplit split(const Eigen::Matrix3d& c, const Eigen::Matrix3d& m,
                   const std::optional<Axes>& nea_a, const std::optional<Axes>& nea_b) {
  PerUnitSplit s;
  if (!nea_a || !nea_b) {
    s.outcome.reason = "no split: a unit has no nea_detrended over the interval";
    return s;
  }
  const double cross_b = nea_b->x * nea_b->x + nea_b->y * nea_b->y;
  if (cross_b <= 0) {
    s.outcome.reason = "no split: unit B's cross-boresight nea_detrended is zero";
    return s;
  }
  s.ratio = (nea_a->x * nea_a->x + nea_a->y * nea_a->y) / cross_b;
  Eigen::Matrix<double, 7, 6> design = Eigen::Matrix<double, 7, 6>::Zero();
  Eigen::Matrix<double, 7, 1> rhs = Eigen::Matrix<double, 7, 1>::Zero();
  int row = 0;
  for (int i = 0; i < 3; ++i) {
    for (int j = i; j < 3; ++j, ++row) {
      if (i == j) design(row, i) = 1.0;
      for (int k = 0; k < 3; ++k) design(row, 3 + k) = m(i, k) * m(j, k);
      rhs(row) = c(i, j);
    }
  }
  design(6, 0) = design(6, 1) = 1.0;
  design(6, 3) = design(6, 4) = -s.ratio;
  const Eigen::Matrix<double, 6, 1> v = design.colPivHouseholderQr().solve(rhs);
  auto three_sigma_of = [](double variance) { return 3.0 * std::sqrt(std::max(0.0, variance)); };
  s.a = {three_sigma_of(v(0)), three_sigma_of(v(1)), three_sigma_of(v(2))};
  s.b = {three_sigma_of(v(3)), three_sigma_of(v(4)), three_sigma_of(v(5))};
  for (std::size_t i = 0; i < 6; ++i) s.negative[i] = v(static_cast<Eigen::Index>(i)) < 0;
  s.outcome.ok = true;
  return s;
}

// Step 8: the white level above white_from_hz, and the rest of the variance below.
void band_split(const Eigen::Matrix3d& c, const RelativeOptions& options, RelativeResult& r) {
  const double nyquist = options.welch.sampling_hz / 2;
  const std::vector<double>* axes[3] = {&r.psd.x, &r.psd.y, &r.psd.z};
  double white[3] = {0, 0, 0}, low[3] = {0, 0, 0};
  for (int a = 0; a < 3; ++a) {
    double sum = 0;
    std::size_t n = 0;
    for (std::size_t j = 0; j < r.psd.frequency_hz.size(); ++j) {
      if (r.psd.frequency_hz[j] < options.white_from_hz) continue;
      sum += (*axes[a])[j];
      ++n;
    }
    const double level = n > 0 ? sum / static_cast<double>(n) : 0.0;
    white[a] = 3.0 * std::sqrt(level * nyquist);
    low[a] = 3.0 * std::sqrt(std::max(0.0, c(a, a) - level * nyquist));
  }
  r.white_3sigma = {white[0], white[1], white[2]};
  r.low_3sigma = {low[0], low[1], low[2]};
}

}  // namespace

RelativeResult relative_attitude(const PreparedSeries& a, const PreparedSeries& b,
                                 const std::optional<Axes>& nea_detrended_a,
                                 const std::optional<Axes>& nea_detrended_b,
                                 const RelativeOptions& options) {
  RelativeResult r;
  const std::vector<std::vector<GridPoint>> runs = grid_runs(a, b, options);  // steps 1–3
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (const auto& run : runs) {
    r.samples += run.size();
    for (const GridPoint& p : run) sum += attitude::attitude_matrix(p.r);
  }
  r.runs = runs.size();
  if (r.samples < 3) {
    r.outcome.reason = "insufficient data: " + std::to_string(r.samples) +
                       " grid points where both units have a series (needs 3)";
    r.band.reason = r.per_unit.outcome.reason = r.outcome.reason;
    return r;
  }
  const Eigen::Matrix3d m = mean_rotation(sum);  // step 4
  r.mounting_deg = std::acos(std::clamp(m(2, 2), -1.0, 1.0)) * 180.0 / std::numbers::pi;

  // Step 5: δ_k from E_k = R_k·Mᵀ ≈ I − [δ×].
  std::vector<std::size_t> run_starts;
  r.residuals.reserve(r.samples);
  for (const auto& run : runs) {
    run_starts.push_back(r.residuals.size());
    for (const GridPoint& p : run) {
      const Eigen::Matrix3d e = attitude::attitude_matrix(p.r) * m.transpose();
      r.residuals.push_back({p.t, 0.5 * (e(1, 2) - e(2, 1)) * kArcsecPerRad,
                             0.5 * (e(2, 0) - e(0, 2)) * kArcsecPerRad,
                             0.5 * (e(0, 1) - e(1, 0)) * kArcsecPerRad});
    }
  }

  // Step 6: 3σ and the covariance, pooled over the runs.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const AxisSample& d : r.residuals) mean += Eigen::Vector3d(d.x, d.y, d.z);
  mean /= static_cast<double>(r.residuals.size());
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  for (const AxisSample& d : r.residuals) {
    const Eigen::Vector3d v = Eigen::Vector3d(d.x, d.y, d.z) - mean;
    c += v * v.transpose();
  }
  c /= static_cast<double>(r.residuals.size() - 1);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      r.covariance[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = c(i, j);
  }
  r.three_sigma = {3 * std::sqrt(c(0, 0)), 3 * std::sqrt(c(1, 1)), 3 * std::sqrt(c(2, 2))};
  r.bounds = three_sigma_bounds(r.three_sigma, r.residuals);
  r.outcome.ok = true;

  // Steps 7–8: the spectrum of every run long enough, and the band split.
  std::vector<std::span<const AxisSample>> spans;
  for (std::size_t i = 0; i < run_starts.size(); ++i) {
    const std::size_t end = i + 1 < run_starts.size() ? run_starts[i + 1] : r.residuals.size();
    spans.emplace_back(r.residuals.data() + run_starts[i], end - run_starts[i]);
  }
  r.psd = welch_psd(spans, options.welch);
  if (r.psd.segments == 0) {
    r.band.reason = "insufficient data: no run of " + std::to_string(options.welch.segment) +
                    " points for the spectrum";
  } else {
    band_split(c, options, r);
    r.band.ok = true;
  }
  r.per_unit = split(c, m, nea_detrended_a, nea_detrended_b);  // step 9
  return r;
}

}  // namespace staracc::analysis
