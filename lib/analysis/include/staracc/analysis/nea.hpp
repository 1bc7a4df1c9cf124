#pragma once
// Noise equivalent angle by the epoch-difference method (METHODS §2, paper §2.2).

#include <vector>

#include "staracc/analysis/figures.hpp"
#include "staracc/analysis/series.hpp"

namespace staracc::analysis {

struct NeaOptions {
  double grid_period_s = 2.0;    // T of the uniform grid
  std::size_t min_samples = 10;  // a segment needs this many samples
  // Resample on the uniform grid with the natural spline (METHODS §2 step 2). Off, the
  // raw samples are differenced as they come, the paper's warned-of error when the
  // sampling is not uniform; kept to show that error, not for results.
  bool resample = true;
};

struct NeaResult {
  Outcome outcome;
  Axes nea;        // 3σ of the increments, the paper's figure
  Axes nea_white;  // nea / √2: per-sample noise if it is white
  Coverage coverage;
};

// The epoch differences Δq_k = q_{k+1}⁻¹ ⊗ q_k as sensor angles in arcseconds, each
// with its segment mean removed (METHODS §2 steps 3–5), `time` = t_k; those of every segment with
// at least min_samples samples, pooled, and the coverage that says what was used.
std::vector<AxisSample> nea_increments(const PreparedSeries& series, const NeaOptions& options,
                                       Coverage* coverage = nullptr);

// 3σ of a pool of increments per axis; insufficient data below two increments.
NeaResult nea_from_increments(std::span<const AxisSample> increments, const Coverage& coverage);

NeaResult noise_equivalent_angle(const PreparedSeries& series, const NeaOptions& options = {});

}  // namespace staracc::analysis
