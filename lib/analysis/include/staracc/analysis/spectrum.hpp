// SPDX-License-Identifier: Apache-2.0
#pragma once
// The power spectral density of series of sensor angles by Welch's method (METHODS §7
// step 7): scipy.signal.welch with a periodic Hann window, constant detrend and density
// scaling.

#include <cstddef>
#include <span>
#include <vector>

#include "staracc/analysis/figures.hpp"

namespace staracc::analysis {

struct WelchOptions {
  std::size_t segment = 256;  // points per segment; segments overlap by half
  double sampling_hz = 0.5;
};

struct Spectrum {
  std::vector<double> frequency_hz;  // j · fs / segment, j = 0 .. segment / 2
  std::vector<double> x, y, z;       // one-sided density, arcsec²/Hz
  std::size_t segments = 0;          // averaged; 0: no run was long enough
};

// The density averaged over every segment of every run; a run shorter than one segment
// gives none.
Spectrum welch_psd(std::span<const std::span<const AxisSample>> runs,
                   const WelchOptions& options = {});

}  // namespace staracc::analysis
