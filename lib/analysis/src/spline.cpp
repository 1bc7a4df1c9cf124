// SPDX-License-Identifier: Apache-2.0
#include "staracc/analysis/spline.hpp"

#include <algorithm>

#include "staracc/core/ensure.hpp"

namespace staracc::analysis {
namespace {

using attitude::Quaternion;

Quaternion axpy(double a, const Quaternion& x, const Quaternion& y) {
  return {a * x.q0 + y.q0, a * x.q1 + y.q1, a * x.q2 + y.q2, a * x.q3 + y.q3};
}
Quaternion scaled(double a, const Quaternion& x) {
  return {a * x.q0, a * x.q1, a * x.q2, a * x.q3};
}
Quaternion minus(const Quaternion& x, const Quaternion& y) {
  return {x.q0 - y.q0, x.q1 - y.q1, x.q2 - y.q2, x.q3 - y.q3};
}

}  // namespace

QuaternionSpline::QuaternionSpline(std::span<const double> t, std::span<const Quaternion> q)
    : t_(t), y_(q), m_(q.size(), Quaternion{0, 0, 0, 0}) {
  STARACC_ENSURE(t.size() == q.size() && t.size() >= 2, "spline needs two or more points");
  const std::size_t n = t_.size();
  // Second derivatives M with M_0 = M_{n−1} = 0 (natural end conditions):
  //   h_{i−1} M_{i−1} + 2(h_{i−1} + h_i) M_i + h_i M_{i+1}
  //     = 6 [(y_{i+1} − y_i)/h_i − (y_i − y_{i−1})/h_{i−1}],  i = 1..n−2.
  // The system is tridiagonal and strictly diagonally dominant, so the Thomas
  // algorithm (Gaussian elimination without pivoting) is stable.
  if (n < 3) return;
  std::vector<double> c(n, 0.0);    // modified super-diagonal
  std::vector<Quaternion>& d = m_;  // the modified right-hand side, solved in place
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double h0 = t_[i] - t_[i - 1];
    const double h1 = t_[i + 1] - t_[i];
    STARACC_ENSURE(h0 > 0 && h1 > 0, "spline times must increase strictly");
    const Quaternion rhs = scaled(6.0, minus(scaled(1.0 / h1, minus(y_[i + 1], y_[i])),
                                             scaled(1.0 / h0, minus(y_[i], y_[i - 1]))));
    const double denom = 2.0 * (h0 + h1) - h0 * c[i - 1];
    c[i] = h1 / denom;
    d[i] = scaled(1.0 / denom, axpy(-h0, d[i - 1], rhs));
  }
  // Back substitution in place: m_[n−2] = d[n−2] already; m_[0] = m_[n−1] = 0 stay.
  for (std::size_t i = n - 2; i-- > 1;) m_[i] = axpy(-c[i], m_[i + 1], d[i]);
}

Quaternion QuaternionSpline::operator()(double x) const {
  STARACC_ENSURE(x >= t_.front() && x <= t_.back(), "spline evaluated outside its knots");
  std::size_t i = hint_;
  if (i + 1 >= t_.size() || x < t_[i] || x > t_[i + 1]) {
    if (i + 2 < t_.size() && x >= t_[i + 1] && x <= t_[i + 2]) {
      ++i;  // the next interval: the common case of a grid walked forward
    } else {
      const auto it = std::upper_bound(t_.begin(), t_.end(), x);
      i = static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(
          it - t_.begin() - 1, 0, static_cast<std::ptrdiff_t>(t_.size()) - 2));
    }
    hint_ = i;
  }
  const double h = t_[i + 1] - t_[i];
  const double a = (t_[i + 1] - x) / h;
  const double b = (x - t_[i]) / h;
  const double ca = (a * a * a - a) * h * h / 6.0;
  const double cb = (b * b * b - b) * h * h / 6.0;
  const Quaternion& y0 = y_[i];
  const Quaternion& y1 = y_[i + 1];
  const Quaternion& m0 = m_[i];
  const Quaternion& m1 = m_[i + 1];
  return attitude::normalized({a * y0.q0 + b * y1.q0 + ca * m0.q0 + cb * m1.q0,
                               a * y0.q1 + b * y1.q1 + ca * m0.q1 + cb * m1.q1,
                               a * y0.q2 + b * y1.q2 + ca * m0.q2 + cb * m1.q2,
                               a * y0.q3 + b * y1.q3 + ca * m0.q3 + cb * m1.q3});
}

SeriesSplines::SeriesSplines(const PreparedSeries& series, std::size_t min_segment)
    : series_(series), min_segment_(min_segment), splines_(series.segments.size()) {}

std::optional<std::size_t> SeriesSplines::segment_holding(double t) const {
  const auto& segs = series_.segments;
  auto it = std::upper_bound(segs.begin(), segs.end(), t,
                             [](double v, const Segment& s) { return v < s.t.front(); });
  if (it == segs.begin()) return std::nullopt;
  --it;
  if (it->size() < min_segment_ || t > it->t.back()) return std::nullopt;
  return static_cast<std::size_t>(it - segs.begin());
}

attitude::Quaternion SeriesSplines::at(std::size_t segment, double t) {
  auto& spline = splines_[segment];
  if (!spline) spline.emplace(series_.segments[segment].t, series_.segments[segment].q);
  return (*spline)(t);
}

std::optional<attitude::Quaternion> SeriesSplines::at(double t) {
  const auto segment = segment_holding(t);
  if (!segment) return std::nullopt;
  return at(*segment, t);
}

}  // namespace staracc::analysis
