// SPDX-License-Identifier: Apache-2.0
#include "staracc/analysis/spectrum.hpp"

#include <complex>
#include <numbers>
#include <unsupported/Eigen/FFT>

namespace staracc::analysis {

Spectrum welch_psd(std::span<const std::span<const AxisSample>> runs, const WelchOptions& options) {
  const std::size_t n = options.segment;
  const std::size_t bins = n / 2 + 1;
  Spectrum s;
  s.frequency_hz.resize(bins);
  for (std::size_t j = 0; j < bins; ++j) {
    s.frequency_hz[j] = static_cast<double>(j) * options.sampling_hz / static_cast<double>(n);
  }
  s.x.assign(bins, 0.0);
  s.y.assign(bins, 0.0);
  s.z.assign(bins, 0.0);

  // The periodic Hann window, w_n = 0.5 − 0.5·cos(2πn/N), and its power.
  std::vector<double> window(n);
  double power = 0;
  for (std::size_t i = 0; i < n; ++i) {
    window[i] = 0.5 - 0.5 * std::cos(2 * std::numbers::pi * static_cast<double>(i) /
                                     static_cast<double>(n));
    power += window[i] * window[i];
  }
  const double scale = 1.0 / (options.sampling_hz * power);

  Eigen::FFT<double> fft;
  std::vector<double> in(n);
  std::vector<std::complex<double>> out;
  auto accumulate = [&](std::span<const AxisSample> seg, double AxisSample::*axis,
                        std::vector<double>& psd) {
    double mean = 0;
    for (const AxisSample& v : seg) mean += v.*axis;
    mean /= static_cast<double>(n);
    for (std::size_t i = 0; i < n; ++i) in[i] = (seg[i].*axis - mean) * window[i];
    fft.fwd(out, in);
    for (std::size_t j = 0; j < bins; ++j) {
      // One-sided: doubled except at 0 and at the Nyquist frequency.
      const double one_sided = (j == 0 || j == n / 2) ? 1.0 : 2.0;
      psd[j] += one_sided * std::norm(out[j]) * scale;
    }
  };
  for (std::span<const AxisSample> run : runs) {
    for (std::size_t first = 0; first + n <= run.size(); first += n / 2) {
      const std::span<const AxisSample> seg = run.subspan(first, n);
      accumulate(seg, &AxisSample::x, s.x);
      accumulate(seg, &AxisSample::y, s.y);
      accumulate(seg, &AxisSample::z, s.z);
      ++s.segments;
    }
  }
  if (s.segments > 0) {
    const double inv = 1.0 / static_cast<double>(s.segments);
    for (std::size_t j = 0; j < bins; ++j) {
      s.x[j] *= inv;
      s.y[j] *= inv;
      s.z[j] *= inv;
    }
  }
  return s;
}

}  // namespace staracc::analysis
