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

double rms(std::span<const double> values) {
  STARACC_ENSURE(!values.empty(), "rms of no values");
  double sum_sq = 0;
  for (double v : values) sum_sq += v * v;
  return std::sqrt(sum_sq / static_cast<double>(values.size()));
}

}  // namespace staracc::analysis
