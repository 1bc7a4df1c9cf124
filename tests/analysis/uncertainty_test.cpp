// SPDX-License-Identifier: Apache-2.0
#include "staracc/analysis/uncertainty.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace staracc::analysis {
namespace {

TEST(ChiSquareQuantile, MatchesTheTables) {
  // Abramowitz & Stegun table 26.8, and χ²(2) = 2·Exp(1): its median is 2 ln 2.
  EXPECT_NEAR(chi_square_quantile(0.975, 1), 5.02389, 1e-5);
  EXPECT_NEAR(chi_square_quantile(0.025, 1), 0.000982069, 1e-9);
  EXPECT_NEAR(chi_square_quantile(0.975, 10), 20.4832, 1e-4);
  EXPECT_NEAR(chi_square_quantile(0.025, 10), 3.24697, 1e-5);
  EXPECT_NEAR(chi_square_quantile(0.5, 2), 2 * std::log(2.0), 1e-10);
  EXPECT_NEAR(chi_square_quantile(0.975, 1000), 1089.53, 0.05);
  EXPECT_NEAR(chi_square_quantile(0.025, 1000), 914.257, 0.05);
  // From 200 degrees of freedom it is Wilson–Hilferty's: the step there is below 3e-5.
  for (const double p : {0.025, 0.5, 0.975}) {
    const double below = chi_square_quantile(p, 199.99999), at = chi_square_quantile(p, 200);
    EXPECT_NEAR(at / below, 1.0, 3e-5) << p;
  }
}

// Gaussian series of unit variance: white, the difference of white noise (an epoch
// difference's MA(1), ρ₁ = −½) and an AR(1) of φ = 0.9.
enum class Kind { kWhite, kDifference, kAutoregressive };
std::vector<double> series(Kind kind, std::size_t n, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> v(n);
  double previous = g(rng), state = g(rng);
  for (double& x : v) {
    const double e = g(rng);
    switch (kind) {
      case Kind::kWhite:
        x = e;
        break;
      case Kind::kDifference:
        x = (e - previous) / std::sqrt(2.0);
        previous = e;
        break;
      case Kind::kAutoregressive:
        state = 0.9 * state + std::sqrt(1 - 0.81) * e;
        x = state;
        break;
    }
  }
  return v;
}

// Bartlett: N / Σρ_k² over all lags; 1.5 for the difference, (1 + φ²)/(1 − φ²) for AR(1).
TEST(EffectiveSamples, AreTheCountOverTheSumOfSquaredAutocorrelations) {
  std::mt19937_64 rng(7);
  const std::size_t n = 2850;
  EXPECT_NEAR(variance_effective_samples(series(Kind::kWhite, n, rng)), n, 0.08 * n);
  EXPECT_NEAR(variance_effective_samples(series(Kind::kDifference, n, rng)), n / 1.5, 0.08 * n);
  EXPECT_NEAR(variance_effective_samples(series(Kind::kAutoregressive, n, rng)), n / 9.526,
              0.25 * n / 9.526);
  EXPECT_EQ(variance_effective_samples(std::vector<double>(10, 3.0)), 10.0);
  EXPECT_EQ(variance_effective_samples(std::vector<double>{1.0, 2.0}), 2.0);
}

// Three axes at once share their transforms (two series to one complex FFT): each
// axis' count is the one it has alone.
TEST(EffectiveSamples, OfThreeAxesAtOnceAreEachAxisAlone) {
  std::mt19937_64 rng(13);
  const std::size_t n = 2000;
  const std::vector<double> x = series(Kind::kAutoregressive, n, rng),
                            y = series(Kind::kAutoregressive, n, rng),
                            z = series(Kind::kDifference, n, rng);
  std::vector<AxisSample> xyz(n);
  for (std::size_t i = 0; i < n; ++i) xyz[i] = {static_cast<double>(i), x[i], y[i], z[i]};
  const AxesBounds b = three_sigma_bounds(Axes{3, 3, 3}, xyz);
  EXPECT_NEAR(b.x.effective_samples, variance_effective_samples(x), 1e-9 * n);
  EXPECT_NEAR(b.y.effective_samples, variance_effective_samples(y), 1e-9 * n);
  EXPECT_NEAR(b.z.effective_samples, variance_effective_samples(z), 1e-9 * n);
  EXPECT_LT(b.x.effective_samples, 0.2 * n);  // the AR(1)s went by the FFT
  // A mean's count sums ρ_k itself: an AR(1) of 0.9 has (1 − φ)/(1 + φ) of N.
  EXPECT_NEAR(mean_effective_samples(x), n * 0.1 / 1.9, 0.5 * n * 0.1 / 1.9);
}

// The point of it: over many series, the 95 % interval holds the true 3σ (3.0 here) in
// about 95 % of them, correlated or not. Counting only N, an AR(1)'s would hold it in
// about half.
TEST(ThreeSigmaBounds, HoldTheTrueValueNineteenTimesInTwenty) {
  std::mt19937_64 rng(11);
  for (const Kind kind : {Kind::kWhite, Kind::kDifference, Kind::kAutoregressive}) {
    int held = 0;
    const int draws = 600;
    for (int d = 0; d < draws; ++d) {
      const std::vector<double> v = series(kind, 1400, rng);
      double m = 0, ss = 0;
      for (double x : v) m += x;
      m /= static_cast<double>(v.size());
      for (double x : v) ss += (x - m) * (x - m);
      const double three_sigma = 3 * std::sqrt(ss / static_cast<double>(v.size() - 1));
      const Bounds b = three_sigma_bounds(three_sigma, variance_effective_samples(v));
      EXPECT_LT(b.lower, three_sigma);
      EXPECT_GT(b.upper, three_sigma);
      if (b.lower <= 3.0 && 3.0 <= b.upper) ++held;
    }
    const double coverage = static_cast<double>(held) / draws;
    EXPECT_GT(coverage, 0.91) << static_cast<int>(kind);
    EXPECT_LT(coverage, 0.985) << static_cast<int>(kind);
  }
}

}  // namespace
}  // namespace staracc::analysis
