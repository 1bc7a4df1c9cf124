// SPDX-License-Identifier: Apache-2.0
#pragma once
// The two units' relative attitude over the whole band (METHODS §7, beyond the paper):
// the platform cancels exactly, and both units' errors remain at every frequency, on
// three axes, at the 2 s rate.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "staracc/analysis/figures.hpp"
#include "staracc/analysis/series.hpp"
#include "staracc/analysis/spectrum.hpp"
#include "staracc/analysis/uncertainty.hpp"

namespace staracc::analysis {

struct RelativeOptions {
  double grid_period_s = 2.0;    // unit A's nominal period: the §2 grid
  std::size_t min_segment = 10;  // step 1: shorter segments are not used
  WelchOptions welch;            // step 7; sampling_hz = 1 / grid_period_s
  double white_from_hz = 0.125;  // step 8: the white level is the mean density above
};

// Step 9: each unit's full-band error, from the covariance of the residuals and one
// assumption that the six equations cannot do without.
struct PerUnitSplit {
  Outcome outcome;
  Axes a, b;         // 3σ of each unit's error in its own axes, arcsec
  double ratio = 0;  // r = A's (nea_detrended x² + y²) / B's
  // Where the least-squares solution gives a negative variance (A x, y, z, then B x, y,
  // z) the model does not fit the measured covariance there (the units' axes are not
  // independent): that axis has no figure, never a 0 (its 3σ above is 0 and unused).
  std::array<bool, 6> negative{};
};

struct RelativeResult {
  Outcome outcome;
  std::size_t samples = 0;  // grid points in runs
  std::size_t runs = 0;
  double mounting_deg = 0;  // acos(M33): the mean angle between the boresights
  Axes three_sigma;         // of δ, pooled over the runs
  AxesBounds bounds;        // three_sigma's 95 % intervals
  std::array<std::array<double, 3>, 3> covariance{};  // of δ, arcsec²
  Outcome band;  // the spectrum and the band split (steps 7–8)
  Spectrum psd;
  Axes white_3sigma, low_3sigma;
  PerUnitSplit per_unit;
  std::vector<AxisSample> residuals;  // δ_k in unit A's axes, arcsec (step 5)
};

// Steps 1–9 from the two units' series prepared with a gap factor of 5 (step 1). The
// split needs both units' nea_detrended over the same interval; without, it says so.
RelativeResult relative_attitude(const PreparedSeries& a, const PreparedSeries& b,
                                 const std::optional<Axes>& nea_detrended_a,
                                 const std::optional<Axes>& nea_detrended_b,
                                 const RelativeOptions& options = {});

}  // namespace staracc::analysis
