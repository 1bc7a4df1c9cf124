// SPDX-License-Identifier: Apache-2.0
#pragma once
// Natural cubic spline through non-uniformly spaced samples, for each of the four
// quaternion components separately (METHODS §2 step 2, §4 step 6).

#include <optional>
#include <span>
#include <vector>

#include "staracc/analysis/series.hpp"
#include "staracc/attitude/quaternion.hpp"

namespace staracc::analysis {

class QuaternionSpline {
 public:
  // t strictly increasing, at least two points; q sign-continuous (a prepared segment).
  // The spline refers to t and q, which must outlive it; it stores only the second
  // derivatives.
  QuaternionSpline(std::span<const double> t, std::span<const attitude::Quaternion> q);

  // The spline at time x, normalised; x within [t.front(), t.back()]. Evaluating at
  // increasing times is fastest: the interval search starts from the last one found.
  attitude::Quaternion operator()(double x) const;

  double front() const { return t_.front(); }
  double back() const { return t_.back(); }

 private:
  std::span<const double> t_;
  std::span<const attitude::Quaternion> y_;
  std::vector<attitude::Quaternion> m_;  // second derivatives at the knots
  mutable std::size_t hint_ = 0;
};

// The splines of a prepared series' segments of at least min_segment samples, each
// built on first use: a unit's attitude at any time its series covers (METHODS §4 step
// 6, §7 step 3). The series must outlive it.
class SeriesSplines {
 public:
  SeriesSplines(const PreparedSeries& series, std::size_t min_segment);

  // The index of the usable segment whose span holds t, if any.
  std::optional<std::size_t> segment_holding(double t) const;
  // That segment's spline at t, normalised.
  attitude::Quaternion at(std::size_t segment, double t);
  // The series at t; nothing where no usable segment holds t.
  std::optional<attitude::Quaternion> at(double t);

 private:
  const PreparedSeries& series_;
  std::size_t min_segment_;
  std::vector<std::optional<QuaternionSpline>> splines_;
};

}  // namespace staracc::analysis
