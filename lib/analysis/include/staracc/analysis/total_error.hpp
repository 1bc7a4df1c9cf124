// SPDX-License-Identifier: Apache-2.0
#pragma once
// Total error by the sliding polynomial window, and the low spatial frequency error
// (METHODS §3, paper §2.3).

#include <array>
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
  // The share of a white noise's variance the window's fit leaves in the residuals: the
  // mean over the samples of 1 − h_i, h_i the leverage of sample i in its window (about
  // 0.9 for W = 80, degree 7; less where short segments put many samples at a window's
  // edge). What the corrected LSFE scales the white noise by.
  double white_gain = 0;
  Coverage coverage;
  std::size_t window = 0;
  std::size_t degree = 0;
};

// The residuals δq_i = q_ref,i⁻¹ ⊗ q_i as sensor angles in arcseconds, one per sample of
// every segment of at least W samples (METHODS §3 steps 1–4), in time order per segment.
// With `white_gain`, also TotalResult::white_gain of them.
std::vector<AxisSample> sliding_window_residuals(const PreparedSeries& series,
                                                 const TotalOptions& options,
                                                 Coverage* coverage = nullptr,
                                                 double* white_gain = nullptr);

// For every sample of every segment of at least W samples: a least-squares fit of a
// degree-d polynomial in normalised time to the window's samples, and the residual
// rotation δq = q_ref⁻¹ ⊗ q as sensor angles.
TotalResult total_error(const PreparedSeries& series, const TotalOptions& options = {});

// lsfe = sqrt(max(0, total² − nea_white²)) per axis (METHODS §3 step 6).
Axes low_spatial_frequency_error(const Axes& total, const Axes& nea_white);

// The 95 % interval of lsfe² = total² − g·nea_white², each square's variance 2·v²/ν
// from its own interval's effective samples (taken as independent, which widens it:
// the white noise is in both), by the normal approximation on the square; its square
// root, the lower bound 0 where lsfe² is not shown above 0 (docs/methods.md). g is 1
// for the paper's LSFE.
AxesBounds low_spatial_frequency_error_bounds(const Axes& total, const AxesBounds& total_bounds,
                                              const Axes& nea_white,
                                              const AxesBounds& nea_white_bounds,
                                              double white_gain = 1);

// The corrected LSFE (docs/methods.md "Corrected LSFE"): the paper's step 6 subtracts
// the whole of nea_white² from total², but the window's fit takes part of the white
// noise out of the residuals with the field-of-view error, and the paper's NEA holds
// the platform's varying rate as well; so a unit whose noise dominates reads 0. This
// subtracts the per-sample white noise of the detrended NEA (nea_detrended / √2)
// scaled by the window's white-noise gain, and gives no plain 0: on an axis where the
// difference is not shown above 0 at 95 %, the figure is only an upper bound.
struct CorrectedLsfe {
  Outcome outcome;
  Axes value;  // sqrt(total² − g·white²) on the axes where it is shown above 0
  // Per axis x, y, z: not shown above 0, so `value` is not a figure there and only
  // bounds.upper is.
  std::array<bool, 3> upper_bound_only{};
  AxesBounds bounds;  // 95 %; lower 0 exactly where upper_bound_only
  double white_gain = 0;
};

CorrectedLsfe corrected_lsfe(const TotalResult& total, const Axes& nea_detrended,
                             const AxesBounds& nea_detrended_bounds);

}  // namespace staracc::analysis
