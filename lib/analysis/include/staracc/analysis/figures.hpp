// SPDX-License-Identifier: Apache-2.0
#pragma once
// Shapes shared by the method results, and the statistics of METHODS §1.

#include <cstddef>
#include <numbers>
#include <span>
#include <string>

namespace staracc::analysis {

inline constexpr double kArcsecPerRad = 180.0 * 3600.0 / std::numbers::pi;
inline constexpr double kArcsecPerDeg = 3600.0;

// One figure per sensor axis, arcseconds: x, y across the boresight, z about it.
struct Axes {
  double x = 0, y = 0, z = 0;
};

// One value per sensor axis at a time: an epoch difference, a residual. Arcseconds.
struct AxisSample {
  double time = 0;
  double x = 0, y = 0, z = 0;
};

// What a method used and what it left out, so that every figure carries its support.
struct Coverage {
  std::size_t samples = 0;           // values that entered the statistic
  std::size_t segments = 0;          // segments long enough for the method
  std::size_t segments_skipped = 0;  // segments too short for it
  std::size_t samples_skipped = 0;   // samples in the skipped segments
};

// The outcome of a method: its figures, or `reason` saying why there are none
// ("insufficient data: ..."). Never NaN, never an exception.
struct Outcome {
  bool ok = false;
  std::string reason;
};

// Sample standard deviation (divisor N − 1) about the mean, METHODS §1. Needs N ≥ 2.
double sample_sigma(std::span<const double> values);

double mean(std::span<const double> values);

// 3σ of each axis of a pool of values (METHODS §1). Needs N ≥ 2.
Axes three_sigma(std::span<const AxisSample> values);

// Root mean square, sqrt(Σv²/N). Needs N ≥ 1.
double rms(std::span<const double> values);

}  // namespace staracc::analysis
