// SPDX-License-Identifier: Apache-2.0
#pragma once
// Total error by the sliding polynomial window, and the low spatial frequency error
// (METHODS §3, paper §2.3).

#include <vector>

#include "staracc/analysis/figures.hpp"
#include "staracc/analysis/nea.hpp"
#include "staracc/analysis/series.hpp"
#include "staracc/analysis/uncertainty.hpp"

namespace staracc::analysis {

inline constexpr std::size_t kMaxDegree = 11;

struct TotalOptions {
  // W = mean star crossing time of the field of view / sampling period = 160 s / 2 s.
  std::size_t window = 80;
  std::size_t degree = 7;  // at most kMaxDegree
};

struct TotalResult {
  Outcome outcome;
  Axes total;               // 3σ of the residuals about the sliding fit
  AxesBounds total_bounds;  // its 95 % interval, from the residuals' autocorrelation
  Coverage coverage;
  std::size_t window = 0;
  std::size_t degree = 0;
};

// The residuals δq_i = q_ref,i⁻¹ ⊗ q_i as sensor angles in arcseconds, one per sample of
// every segment of at least W samples (METHODS §3 steps 1–4), in time order per segment.
std::vector<AxisSample> sliding_window_residuals(const PreparedSeries& series,
                                                 const TotalOptions& options,
                                                 Coverage* coverage = nullptr);

// For every sample of every segment of at least W samples: a least-squares fit of a
// degree-d polynomial in normalised time to the window's samples, and the residual
// rotation δq = q_ref⁻¹ ⊗ q as sensor angles.
TotalResult total_error(const PreparedSeries& series, const TotalOptions& options = {});

// lsfe = sqrt(max(0, total² − nea_white²)) per axis (METHODS §3 step 6).
Axes low_spatial_frequency_error(const Axes& total, const Axes& nea_white);

// The 95 % interval of lsfe² = total² − nea_white², each square's variance 2·v²/ν from
// its own interval's effective samples (taken as independent, which widens it: the
// white noise is in both), by the normal approximation on the square; its square
// root, the lower bound 0 where lsfe² is not shown above 0 (docs/methods.md).
AxesBounds low_spatial_frequency_error_bounds(const Axes& total, const AxesBounds& total_bounds,
                                              const Axes& nea_white,
                                              const AxesBounds& nea_white_bounds);

}  // namespace staracc::analysis
