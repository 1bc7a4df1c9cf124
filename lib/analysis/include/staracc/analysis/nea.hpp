// SPDX-License-Identifier: Apache-2.0
#pragma once
// Noise equivalent angle by the epoch-difference method (METHODS §2, paper §2.2).

#include <vector>

#include "staracc/analysis/figures.hpp"
#include "staracc/analysis/series.hpp"
#include "staracc/analysis/uncertainty.hpp"

namespace staracc::analysis {

struct NeaOptions {
  double grid_period_s = 2.0;    // T of the uniform grid
  std::size_t min_samples = 10;  // a segment needs this many samples
  // Resample on the uniform grid with the natural spline (METHODS §2 step 2). Off, the
  // raw samples are differenced as they come, the paper's warned-of error when the
  // sampling is not uniform; kept to show that error, not for results.
  bool resample = true;
  // METHODS §2 step 8: the sliding window W (increments) whose mean nea_detrended
  // removes; the unit's W of §3.
  std::size_t detrend_window = 80;
};

struct NeaResult {
  Outcome outcome;
  Axes nea;        // 3σ of the increments, the paper's figure
  Axes nea_white;  // nea / √2: per-sample noise if it is white
  // The increments less their sliding-window mean instead of the segment mean: the
  // sensor's noise where the platform's rate varies within a segment.
  Axes nea_detrended;
  std::size_t detrend_window = 0;  // W of nea_detrended
  // Each figure's 95 % interval (docs/methods.md "Uncertainty"): nea's and
  // nea_detrended's from their own series, nea_white's nea's scaled.
  AxesBounds nea_bounds, nea_white_bounds, nea_detrended_bounds;
  Coverage coverage;
};

// The epoch differences Δq_k = q_{k+1}⁻¹ ⊗ q_k as sensor angles in arcseconds, each
// with its segment mean removed (METHODS §2 steps 3–5), `time` = t_k; those of every
// segment with at least min_samples samples, pooled, and the coverage that says what
// was used. `segment_starts` gets the index of each segment's first increment.
std::vector<AxisSample> nea_increments(const PreparedSeries& series, const NeaOptions& options,
                                       Coverage* coverage = nullptr,
                                       std::vector<std::size_t>* segment_starts = nullptr);

// 3σ of a pool of increments per axis; insufficient data below two increments. No
// nea_detrended: that needs the segments (detrended_three_sigma); no intervals (the
// star-count bins make many NEAs and want none): put_nea_bounds.
NeaResult nea_from_increments(std::span<const AxisSample> increments, const Coverage& coverage);

// nea's and nea_white's 95 % intervals, from the increments nea was made of.
void put_nea_bounds(NeaResult& result, std::span<const AxisSample> increments);

// METHODS §2 step 8: each increment k less the mean of increments s..s+W−1 of its
// segment, s = min(max(k − W/2, 0), m − W) for a segment of m > W increments (the
// segment mean where m ≤ W), then 3σ per axis pooled over the segments.
// With `bounds`, their 95 % intervals from the detrended series.
Axes detrended_three_sigma(std::span<const AxisSample> increments,
                           std::span<const std::size_t> segment_starts, std::size_t window,
                           AxesBounds* bounds = nullptr);

NeaResult noise_equivalent_angle(const PreparedSeries& series, const NeaOptions& options = {});

}  // namespace staracc::analysis
