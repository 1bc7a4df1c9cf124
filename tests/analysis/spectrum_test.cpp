// SPDX-License-Identifier: Apache-2.0
#include "staracc/analysis/spectrum.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace staracc::analysis {
namespace {

std::vector<AxisSample> series(std::size_t n, const std::function<double(std::size_t)>& x) {
  std::vector<AxisSample> v;
  for (std::size_t i = 0; i < n; ++i) v.push_back({2.0 * static_cast<double>(i), x(i), 0, 0});
  return v;
}

// A sine on bin 32 of 256 at 0.5 Hz: its power, A²/2, all near that bin.
TEST(Welch, ASineIsItsPowerAtItsFrequency) {
  const double amplitude = 3.0;
  const auto v = series(4096, [&](std::size_t i) {
    return amplitude * std::sin(2 * std::numbers::pi * 32.0 * static_cast<double>(i) / 256.0);
  });
  const std::span<const AxisSample> run(v);
  const Spectrum s = welch_psd(std::span(&run, 1));
  ASSERT_EQ(s.frequency_hz.size(), 129u);
  EXPECT_DOUBLE_EQ(s.frequency_hz[128], 0.25);
  EXPECT_EQ(s.segments, 4096u / 128 - 1);
  const auto peak = std::max_element(s.x.begin(), s.x.end()) - s.x.begin();
  EXPECT_EQ(peak, 32);
  double power = 0;
  for (double p : s.x) power += p * (0.5 / 256);
  EXPECT_NEAR(power, amplitude * amplitude / 2, 0.01 * amplitude * amplitude / 2);
}

// White noise of variance σ² has the flat one-sided density σ² / (fs / 2).
TEST(Welch, WhiteNoiseHasAFlatDensityOfItsVarianceOverTheNyquistBand) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 2.0);
  const auto v = series(std::size_t{256} * 200, [&](std::size_t) { return g(rng); });
  const std::span<const AxisSample> run(v);
  const Spectrum s = welch_psd(std::span(&run, 1));
  double mean = 0;
  for (std::size_t j = 8; j < 120; ++j) mean += s.x[j] / 112.0;
  EXPECT_NEAR(mean, 4.0 / 0.25, 0.03 * 16.0);
  EXPECT_EQ(s.y[10], 0.0);
}

TEST(Welch, ARunShorterThanASegmentGivesNoSegment) {
  const auto v = series(255, [](std::size_t i) { return static_cast<double>(i % 3); });
  const std::span<const AxisSample> run(v);
  EXPECT_EQ(welch_psd(std::span(&run, 1)).segments, 0u);
}

}  // namespace
}  // namespace staracc::analysis
