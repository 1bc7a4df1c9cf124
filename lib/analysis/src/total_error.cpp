#include "staracc/analysis/total_error.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "staracc/attitude/rotation.hpp"
#include "staracc/core/ensure.hpp"

namespace staracc::analysis {
namespace {

using attitude::Quaternion;

// Legendre polynomials P_0..P_d at τ ∈ [−1, 1] by Bonnet's recurrence
// (k+1)P_{k+1} = (2k+1)τP_k − kP_{k−1}.
template <class Row>
void legendre_row(double tau, std::size_t degree, Row&& row) {
  row(0) = 1.0;
  if (degree >= 1) row(1) = tau;
  for (std::size_t k = 1; k < degree; ++k) {
    const auto kd = static_cast<double>(k);
    row(static_cast<Eigen::Index>(k + 1)) =
        ((2 * kd + 1) * tau * row(static_cast<Eigen::Index>(k)) -
         kd * row(static_cast<Eigen::Index>(k - 1))) /
        (kd + 1);
  }
}

// The sliding-window residuals of one segment, appended per axis in arcseconds.
//
// Numerics: the fit is by normal equations in the Legendre basis of the normalised time
// τ ∈ [−1, 1] (METHODS §3 step 2). On the near-uniform 2 s grid these polynomials are
// nearly orthogonal, so the 8 × 8 Gram matrix has a condition number of about ten
// (monomials in raw seconds would give 1e30) and its Cholesky factorisation loses no
// digit that matters: the residuals are exact to about 1e-12 rad, far below the
// 2^-30 telemetry quantum. The fitted value at τ_i is h·y with weights h = P G⁻¹ p(τ_i),
// so one solve per evaluated sample serves all four quaternion components.
class WindowFitter {
 public:
  WindowFitter(std::size_t window, std::size_t degree)
      : w_(static_cast<Eigen::Index>(window)),
        m_(static_cast<Eigen::Index>(degree + 1)),
        degree_(degree),
        basis_(w_, m_),
        gram_(m_, m_),
        p_(m_),
        weights_(w_) {}

  void fit_segment(const Segment& seg, std::vector<double>& x, std::vector<double>& y,
                   std::vector<double>& z) {
    const auto n = static_cast<Eigen::Index>(seg.size());
    const Eigen::Index half = w_ / 2;
    // Window s serves sample i when s = min(max(i − W/2, 0), n − W) (step 1): window 0
    // serves i ≤ W/2, the last window serves i ≥ n − W + W/2, every other window s
    // serves i = s + W/2 alone.
    for (Eigen::Index s = 0; s + w_ <= n; ++s) {
      const Eigen::Index first = s == 0 ? 0 : s + half;
      const Eigen::Index last = s + w_ == n ? n - 1 : s + half;
      prepare_window(seg, s);
      for (Eigen::Index i = first; i <= last; ++i) {
        const Quaternion ref = fitted(seg, s, i);
        const Quaternion dq = attitude::conjugate(ref) * seg.q[static_cast<std::size_t>(i)];
        const attitude::SensorAngles a = attitude::sensor_angles(dq);  // step 4
        x.push_back(a.x * kArcsecPerRad);
        y.push_back(a.y * kArcsecPerRad);
        z.push_back(a.z * kArcsecPerRad);
      }
    }
  }

 private:
  double tau(const Segment& seg, Eigen::Index i) const {
    return (seg.t[static_cast<std::size_t>(i)] - t_mid_) / h_;
  }

  void prepare_window(const Segment& seg, Eigen::Index s) {
    // Step 2: τ = (t − t_mid)/h over the window's first and last sample times.
    const double t0 = seg.t[static_cast<std::size_t>(s)];
    const double t1 = seg.t[static_cast<std::size_t>(s + w_ - 1)];
    t_mid_ = 0.5 * (t0 + t1);
    h_ = 0.5 * (t1 - t0);
    for (Eigen::Index k = 0; k < w_; ++k) {
      legendre_row(tau(seg, s + k), degree_, basis_.row(k));
    }
    gram_.setZero();
    gram_.selfadjointView<Eigen::Lower>().rankUpdate(basis_.transpose());
    llt_.compute(gram_);
    STARACC_ENSURE(llt_.info() == Eigen::Success,
                   "window Gram matrix not positive definite (times not increasing?)");
  }

  Quaternion fitted(const Segment& seg, Eigen::Index s, Eigen::Index i) {
    legendre_row(tau(seg, i), degree_, p_);
    weights_.noalias() = basis_ * llt_.solve(p_);
    Quaternion r{0, 0, 0, 0};
    for (Eigen::Index k = 0; k < w_; ++k) {
      const Quaternion& q = seg.q[static_cast<std::size_t>(s + k)];
      const double h = weights_(k);
      r.q0 += h * q.q0;
      r.q1 += h * q.q1;
      r.q2 += h * q.q2;
      r.q3 += h * q.q3;
    }
    return attitude::normalized(r);  // step 3
  }

  Eigen::Index w_, m_;
  std::size_t degree_;
  Eigen::MatrixXd basis_;  // W × (d+1): the window's Legendre rows
  Eigen::MatrixXd gram_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::VectorXd p_;
  Eigen::VectorXd weights_;
  double t_mid_ = 0, h_ = 1;
};

}  // namespace

TotalResult total_error(const PreparedSeries& series, const TotalOptions& options) {
  STARACC_ENSURE(options.window > options.degree, "window must exceed the degree");
  TotalResult r;
  r.window = options.window;
  r.degree = options.degree;
  std::vector<double> x, y, z;
  WindowFitter fitter(options.window, options.degree);
  for (const Segment& seg : series.segments) {
    if (seg.size() < options.window) {
      ++r.coverage.segments_skipped;
      r.coverage.samples_skipped += seg.size();
      continue;
    }
    ++r.coverage.segments;
    fitter.fit_segment(seg, x, y, z);
  }
  r.coverage.samples = x.size();
  if (x.size() < 2) {
    r.outcome.reason = "insufficient data: no segment of " + std::to_string(options.window) +
                       " samples or more (" + std::to_string(options.window * 2) +
                       " s at the 2 s rate) without a gap";
    return r;
  }
  r.total = {3.0 * sample_sigma(x), 3.0 * sample_sigma(y), 3.0 * sample_sigma(z)};  // step 5
  r.outcome.ok = true;
  return r;
}

Axes low_spatial_frequency_error(const Axes& total, const Axes& nea_white) {
  auto part = [](double t, double n) { return std::sqrt(std::max(0.0, t * t - n * n)); };
  return {part(total.x, nea_white.x), part(total.y, nea_white.y), part(total.z, nea_white.z)};
}

}  // namespace staracc::analysis
