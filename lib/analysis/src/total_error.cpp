// SPDX-License-Identifier: Apache-2.0
#include "staracc/analysis/total_error.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <utility>

#include "staracc/attitude/rotation.hpp"
#include "staracc/core/ensure.hpp"

namespace staracc::analysis {
namespace {

using attitude::Quaternion;

// The Cholesky factor L Lᵀ = G of a small fixed-size positive definite matrix, and
// solves with it. Written out for M ≤ 8 because Eigen's LLT, even of a fixed 8 × 8
// matrix, goes through its general blocked kernels (matrix-vector products of
// run-time size): the factorisation was a quarter of the sliding fit, which is a third
// of an orbit's job (issue 10's 5 ms). Same arithmetic as LLT, in another order.
template <int M>
class SmallCholesky {
 public:
  using Mat = Eigen::Matrix<double, M, M>;
  using Vec = Eigen::Matrix<double, M, 1>;

  // Factors the lower half of `g`; false when it is not positive definite.
  bool compute(const Mat& g) {
    for (int j = 0; j < M; ++j) {
      double d = g(j, j);
      for (int k = 0; k < j; ++k) d -= l_(j, k) * l_(j, k);
      if (!(d > 0)) return false;
      l_(j, j) = std::sqrt(d);
      inv_diag_(j) = 1.0 / l_(j, j);
      for (int i = j + 1; i < M; ++i) {
        double v = g(i, j);
        for (int k = 0; k < j; ++k) v -= l_(i, k) * l_(j, k);
        l_(i, j) = v * inv_diag_(j);
      }
    }
    return true;
  }

  // x with G x = b: L y = b forward, then Lᵀ x = y backward.
  Vec solve(const Vec& b) const {
    Vec y;
    for (int i = 0; i < M; ++i) {
      double v = b(i);
      for (int k = 0; k < i; ++k) v -= l_(i, k) * y(k);
      y(i) = v * inv_diag_(i);
    }
    Vec x;
    for (int i = M - 1; i >= 0; --i) {
      double v = y(i);
      for (int k = i + 1; k < M; ++k) v -= l_(k, i) * x(k);
      x(i) = v * inv_diag_(i);
    }
    return x;
  }

 private:
  Mat l_ = Mat::Zero();
  Vec inv_diag_ = Vec::Ones();
};

// The sliding-window residuals of one segment, appended per axis in arcseconds.
//
// What is fitted (METHODS §3): for each sample i, a degree-d least-squares polynomial
// through the W samples of its window s(i), evaluated at t_i. A polynomial space is the
// same whatever affine map of time it is written in, so the fit does not depend on
// the normalisation; the normalisation only decides how well the arithmetic goes.
//
// How it is computed: normal equations G c = R in a Legendre basis of normalised time,
// with G = Σ p(τ)p(τ)ᵀ and R = Σ p(τ) qᵀ over the window. Consecutive windows share
// W − 1 samples, so G and R slide: add the sample that enters, remove the one that
// leaves, O(d²) per window instead of O(W·d²). The normalisation τ = (t − t_mid)/h
// maps the span of a block of kBlock consecutive windows onto [−1, 1] and is renewed,
// with G and R summed afresh, at each block: every window then lies inside [−1, 1],
// where the Legendre polynomials over near-uniform samples are far better conditioned
// than monomials, and the sliding sums see at most kBlock additions and removals
// before they are rebuilt, so rounding cannot accumulate. The residuals agree with a
// Householder QR fit of every window in its own normalised time to better than
// 1e-6 arcsec (total_error_test; measured 4e-8″ at d = 7 with kBlock = 32).
template <int M>
class SlidingWindowFit {
 public:
  using Vec = Eigen::Matrix<double, M, 1>;
  using Mat = Eigen::Matrix<double, M, M>;
  using Rhs = Eigen::Matrix<double, M, 4>;

  explicit SlidingWindowFit(std::size_t window) : w_(window) {}

  // Appends the segment's residuals to `out`, and to `kept` each one's share of a white
  // noise's variance that the fit leaves in it, 1 − h_i (h_i the leverage of sample i
  // in its window: p(τ_i)ᵀ G⁻¹ p(τ_i)).
  void fit_segment(const Segment& seg, std::vector<AxisSample>& out, double& kept) {
    const std::size_t n = seg.size();
    const std::size_t half = w_ / 2;
    const std::size_t last_window = n - w_;
    for (std::size_t block = 0; block <= last_window; block += kBlock) {
      const std::size_t block_end = std::min(block + kBlock - 1, last_window);
      normalise_to(seg.t[block], seg.t[block_end + w_ - 1]);
      gram_.setZero();
      rhs_.setZero();
      for (std::size_t k = block; k < block + w_; ++k) accumulate(seg, k, +1.0);
      for (std::size_t s = block; s <= block_end; ++s) {
        if (s > block) {
          accumulate(seg, s - 1, -1.0);
          accumulate(seg, s + w_ - 1, +1.0);
        }
        const bool factored = cholesky_.compute(gram_);
        STARACC_ENSURE(factored,
                       "window Gram matrix not positive definite (times not increasing?)");
        // Window s serves sample i when s = min(max(i − W/2, 0), n − W) (step 1): the
        // first window serves i ≤ W/2, the last serves i ≥ n − W + W/2, every other
        // window serves i = s + W/2 alone.
        const std::size_t first = s == 0 ? 0 : s + half;
        const std::size_t last = s == last_window ? n - 1 : s + half;
        for (std::size_t i = first; i <= last; ++i) out.push_back(residual(seg, i, kept));
      }
    }
  }

 private:
  static constexpr std::size_t kBlock = 32;
  static constexpr auto kTerms = static_cast<std::size_t>(M);
  // Bonnet's coefficients (2k+1)/(k+1) and k/(k+1), so the recurrence has no division.
  static constexpr auto kBonnetA = [] {
    std::array<double, kTerms> a{};
    for (std::size_t k = 0; k < kTerms; ++k)
      a[k] = (2.0 * static_cast<double>(k) + 1) / static_cast<double>(k + 1);
    return a;
  }();
  static constexpr auto kBonnetB = [] {
    std::array<double, kTerms> b{};
    for (std::size_t k = 0; k < kTerms; ++k)
      b[k] = static_cast<double>(k) / static_cast<double>(k + 1);
    return b;
  }();

  // τ = (t − t_mid)/h over [t0, t1]: the span of all the windows of a block.
  void normalise_to(double t0, double t1) {
    t_mid_ = 0.5 * (t0 + t1);
    inv_h_ = 2.0 / (t1 - t0);
  }

  // Legendre polynomials P_0..P_{M−1} at τ by Bonnet's recurrence
  // (k+1)P_{k+1} = (2k+1)τP_k − kP_{k−1}.
  Vec basis(double t) const {
    const double tau = (t - t_mid_) * inv_h_;
    Vec p;
    p(0) = 1.0;
    if constexpr (M > 1) p(1) = tau;
    for (int k = 1; k + 1 < M; ++k) {
      const auto ku = static_cast<std::size_t>(k);
      p(k + 1) = kBonnetA[ku] * tau * p(k) - kBonnetB[ku] * p(k - 1);
    }
    return p;
  }

  void accumulate(const Segment& seg, std::size_t k, double sign) {
    // Plain loops: for 8 × 8 these beat Eigen's general rank-update kernels severalfold.
    const Vec p = basis(seg.t[k]);
    const attitude::Quaternion& q = seg.q[k];
    for (int a = 0; a < M; ++a) {
      const double sp = sign * p(a);
      for (int b = 0; b <= a; ++b) gram_(a, b) += sp * p(b);  // LLT reads the lower half
      rhs_(a, 0) += sp * q.q0;
      rhs_(a, 1) += sp * q.q1;
      rhs_(a, 2) += sp * q.q2;
      rhs_(a, 3) += sp * q.q3;
    }
  }

  AxisSample residual(const Segment& seg, std::size_t i, double& kept) const {
    // q_ref = p(τ_i)ᵀ G⁻¹ R: one solve for the four components (step 3).
    const Vec p = basis(seg.t[i]);
    const Vec w = cholesky_.solve(p);
    kept += 1.0 - p.dot(w);
    attitude::Quaternion f{0, 0, 0, 0};
    for (int a = 0; a < M; ++a) {
      f.q0 += w(a) * rhs_(a, 0);
      f.q1 += w(a) * rhs_(a, 1);
      f.q2 += w(a) * rhs_(a, 2);
      f.q3 += w(a) * rhs_(a, 3);
    }
    const attitude::Quaternion ref = attitude::normalized(f);
    const attitude::Quaternion dq = attitude::conjugate(ref) * seg.q[i];  // step 4
    const attitude::SensorAngles a = attitude::sensor_angles(dq);
    return {seg.t[i], a.x * kArcsecPerRad, a.y * kArcsecPerRad, a.z * kArcsecPerRad};
  }

  std::size_t w_;
  Mat gram_;
  Rhs rhs_;
  SmallCholesky<M> cholesky_;
  double t_mid_ = 0, inv_h_ = 1;
};

// Fixed-size matrices make the O(d²) window updates fast; the degree picks the size.
template <int M>
void fit_all(const PreparedSeries& series, std::size_t window, Coverage& coverage,
             std::vector<AxisSample>& out, double& kept) {
  SlidingWindowFit<M> fitter(window);
  for (const Segment& seg : series.segments) {
    if (seg.size() < window) {
      ++coverage.segments_skipped;
      coverage.samples_skipped += seg.size();
      continue;
    }
    ++coverage.segments;
    fitter.fit_segment(seg, out, kept);
  }
}

template <int... Ds>
void fit_by_degree(std::size_t degree, std::integer_sequence<int, Ds...>,
                   const PreparedSeries& series, std::size_t window, Coverage& coverage,
                   std::vector<AxisSample>& out, double& kept) {
  ((degree == static_cast<std::size_t>(Ds) ? fit_all<Ds + 1>(series, window, coverage, out, kept)
                                           : void()),
   ...);
}

}  // namespace

std::vector<AxisSample> sliding_window_residuals(const PreparedSeries& series,
                                                 const TotalOptions& options, Coverage* coverage,
                                                 double* white_gain) {
  STARACC_ENSURE(options.window > options.degree, "window must exceed the degree");
  STARACC_ENSURE(options.degree <= kMaxDegree, "polynomial degree above the supported maximum");
  Coverage cov;
  std::vector<AxisSample> out;
  double kept = 0;
  fit_by_degree(options.degree, std::make_integer_sequence<int, kMaxDegree + 1>{}, series,
                options.window, cov, out, kept);
  cov.samples = out.size();
  if (coverage != nullptr) *coverage = cov;
  if (white_gain != nullptr) *white_gain = out.empty() ? 0 : kept / static_cast<double>(out.size());
  return out;
}

TotalResult total_error(const PreparedSeries& series, const TotalOptions& options) {
  TotalResult r;
  r.window = options.window;
  r.degree = options.degree;
  const std::vector<AxisSample> res =
      sliding_window_residuals(series, options, &r.coverage, &r.white_gain);
  if (res.size() < 2) {
    r.outcome.reason = "insufficient data: no segment of " + std::to_string(options.window) +
                       " samples or more without a gap";
    return r;
  }
  r.total = three_sigma(res);  // step 5
  r.total_bounds = three_sigma_bounds(r.total, res);
  r.outcome.ok = true;
  return r;
}

Axes low_spatial_frequency_error(const Axes& total, const Axes& nea_white) {
  auto part = [](double t, double n) { return std::sqrt(std::max(0.0, t * t - n * n)); };
  return {part(total.x, nea_white.x), part(total.y, nea_white.y), part(total.z, nea_white.z)};
}

AxesBounds low_spatial_frequency_error_bounds(const Axes& total, const AxesBounds& total_bounds,
                                              const Axes& nea_white,
                                              const AxesBounds& nea_white_bounds,
                                              double white_gain) {
  auto one = [white_gain](double t, const Bounds& tb, double n, const Bounds& nb) {
    const double t2 = t * t, n2 = white_gain * n * n;
    const double nu_t = std::max(1.0, tb.effective_samples - 1);
    const double nu_n = std::max(1.0, nb.effective_samples - 1);
    const double sd = std::sqrt(2 * t2 * t2 / nu_t + 2 * n2 * n2 / nu_n);
    const double square = t2 - n2;
    // The effective samples of the difference, as a χ² of the same variance would have.
    const double effective = square > 0 ? 2 * square * square / (sd * sd) + 1 : 0;
    return Bounds{std::sqrt(std::max(0.0, square - kZ95 * sd)),
                  std::sqrt(std::max(0.0, square + kZ95 * sd)), effective};
  };
  return {one(total.x, total_bounds.x, nea_white.x, nea_white_bounds.x),
          one(total.y, total_bounds.y, nea_white.y, nea_white_bounds.y),
          one(total.z, total_bounds.z, nea_white.z, nea_white_bounds.z)};
}

CorrectedLsfe corrected_lsfe(const TotalResult& total, const Axes& nea_detrended,
                             const AxesBounds& nea_detrended_bounds) {
  CorrectedLsfe c;
  c.white_gain = total.white_gain;
  // Of one sample: the difference of two independent samples has √2 times their σ
  // (METHODS §2 step 7); the sliding mean the detrending subtracts telescopes to
  // (n_{s+W} − n_s)/W, so it takes O(1/W²) of the variance, nothing to correct.
  const double k = 1 / std::numbers::sqrt2;
  const Axes white{nea_detrended.x * k, nea_detrended.y * k, nea_detrended.z * k};
  const AxesBounds white_bounds = scaled(nea_detrended_bounds, k);
  c.bounds = low_spatial_frequency_error_bounds(total.total, total.total_bounds, white,
                                                white_bounds, c.white_gain);
  const double t[3] = {total.total.x, total.total.y, total.total.z};
  const double w[3] = {white.x, white.y, white.z};
  const Bounds* b[3] = {&c.bounds.x, &c.bounds.y, &c.bounds.z};
  double v[3];
  for (std::size_t i = 0; i < 3; ++i) {
    const double square = t[i] * t[i] - c.white_gain * w[i] * w[i];
    c.upper_bound_only[i] = !(b[i]->lower > 0);
    v[i] = c.upper_bound_only[i] ? 0 : std::sqrt(square);
  }
  c.value = {v[0], v[1], v[2]};
  c.outcome.ok = true;
  return c;
}

}  // namespace staracc::analysis
