// SPDX-License-Identifier: Apache-2.0
#include "staracc/analysis/figures.hpp"

#include <cmath>

#include "staracc/core/ensure.hpp"

namespace staracc::analysis {

double mean(std::span<const double> values) {
  STARACC_ENSURE(!values.empty(), "mean of no values");
  double sum = 0;
  for (double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

double sample_sigma(std::span<const double> values) {
  STARACC_ENSURE(values.size() >= 2, "sigma needs at least two values");
  // Two passes: the mean first, then the squares about it, which keeps the digits
  // that a one-pass Σv² − N·mean² would cancel away.
  const double m = mean(values);
  double sum_sq = 0;
  for (double v : values) sum_sq += (v - m) * (v - m);
  return std::sqrt(sum_sq / static_cast<double>(values.size() - 1));
}

Axes three_sigma(std::span<const AxisSample> values) {
  STARACC_ENSURE(values.size() >= 2, "sigma needs at least two values");
  // Two passes, as sample_sigma, over the three axes at once.
  Axes m, ss;
  for (const AxisSample& v : values) {
    m.x += v.x;
    m.y += v.y;
    m.z += v.z;
  }
  const double n = static_cast<double>(values.size());
  m = {m.x / n, m.y / n, m.z / n};
  for (const AxisSample& v : values) {
    ss.x += (v.x - m.x) * (v.x - m.x);
    ss.y += (v.y - m.y) * (v.y - m.y);
    ss.z += (v.z - m.z) * (v.z - m.z);
  }
  return {3.0 * std::sqrt(ss.x / (n - 1)), 3.0 * std::sqrt(ss.y / (n - 1)),
          3.0 * std::sqrt(ss.z / (n - 1))};
}

double rms(std::span<const double> values) {
  STARACC_ENSURE(!values.empty(), "rms of no values");
  double sum_sq = 0;
  for (double v : values) sum_sq += v * v;
  return std::sqrt(sum_sq / static_cast<double>(values.size()));
}

}  // namespace staracc::analysis
