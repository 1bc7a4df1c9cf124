#pragma once
// Total error by the sliding polynomial window, and the low spatial frequency error
// (METHODS §3, paper §2.3).

#include "staracc/analysis/figures.hpp"
#include "staracc/analysis/nea.hpp"
#include "staracc/analysis/series.hpp"

namespace staracc::analysis {

struct TotalOptions {
  // W = mean star crossing time of the field of view / sampling period = 160 s / 2 s.
  std::size_t window = 80;
  std::size_t degree = 7;
};

struct TotalResult {
  Outcome outcome;
  Axes total;  // 3σ of the residuals about the sliding fit
  Coverage coverage;
  std::size_t window = 0;
  std::size_t degree = 0;
};

// For every sample of every segment of at least W samples: a least-squares fit of a
// degree-d polynomial in normalised time to the window's samples, and the residual
// rotation δq = q_ref⁻¹ ⊗ q as sensor angles.
TotalResult total_error(const PreparedSeries& series, const TotalOptions& options = {});

// lsfe = sqrt(max(0, total² − nea_white²)) per axis (METHODS §3 step 6).
Axes low_spatial_frequency_error(const Axes& total, const Axes& nea_white);

}  // namespace staracc::analysis
