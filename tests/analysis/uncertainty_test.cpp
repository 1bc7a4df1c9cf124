// SPDX-License-Identifier: Apache-2.0
#include "staracc/analysis/uncertainty.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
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

// Series of unit variance: Gaussian white noise, the difference of white noise (an
// epoch difference's MA(1), ρ₁ = −½), an AR(1) of φ = 0.9, and white noise of variance
// ½ plus a sine of amplitude 1 and period 20 samples at a random phase (a
// field-of-view error in the window's residuals), and white noise whose σ swings by
// ±40 % over 450 samples (a star count's swing).
enum class Kind { kWhite, kDifference, kAutoregressive, kPeriodic, kSwinging };
std::vector<double> series(Kind kind, std::size_t n, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> phase(0.0, 2 * std::numbers::pi);
  std::vector<double> v(n);
  double previous = g(rng), state = g(rng);
  const double phi = phase(rng);
  for (std::size_t i = 0; i < n; ++i) {
    double& x = v[i];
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
      case Kind::kSwinging:
        x = e * (1 + 0.4 * std::sin(2 * std::numbers::pi * static_cast<double>(i) / 450 + phi)) /
            std::sqrt(1.08);
        break;
      case Kind::kPeriodic:
        x = std::sqrt(0.5) * e + std::sin(2 * std::numbers::pi * static_cast<double>(i) / 20 + phi);
        break;
    }
  }
  return v;
}

// For a Gaussian series the count is Bartlett's N / Σρ_k² over all lags: 1.5 for the
// difference, (1 + φ²)/(1 − φ²) for the AR(1); both estimates have it, each with a
// spread from series to series, so this takes the median of 41. The sine misleads
// Bartlett's formula (1.5 % of N) and a noise level that swings slowly misleads batch
// means (a simulated orbit's NEA increments: 412 of 2,850): the larger of the two is near N for
// both, as their sample variances hardly vary from draw to draw.
TEST(EffectiveSamples, AreThoseOfTheSpreadOfTheSampleVariance) {
  std::mt19937_64 rng(7);
  const std::size_t n = 2850;
  auto median = [&](Kind kind) {
    std::vector<double> v;
    for (int i = 0; i < 41; ++i) v.push_back(variance_effective_samples(series(kind, n, rng)));
    std::nth_element(v.begin(), v.begin() + 20, v.end());
    return v[20];
  };
  EXPECT_GT(median(Kind::kWhite), 0.9 * n);
  EXPECT_NEAR(median(Kind::kDifference), n / 1.5, 0.12 * n / 1.5);
  EXPECT_NEAR(median(Kind::kAutoregressive), n / 9.526, 0.2 * n / 9.526);
  EXPECT_GT(median(Kind::kPeriodic), 0.9 * n);
  EXPECT_GT(median(Kind::kSwinging), 0.75 * n);
  EXPECT_EQ(variance_effective_samples(std::vector<double>(10, 3.0)), 10.0);
  EXPECT_EQ(variance_effective_samples(std::vector<double>{1.0, 2.0}), 2.0);
}

// Three axes at once: each axis' count is the one it has alone; and a mean's count
// sums ρ_k itself: an AR(1) of 0.9 has (1 − φ)/(1 + φ) of N.
TEST(EffectiveSamples, OfThreeAxesAtOnceAreEachAxisAlone) {
  std::mt19937_64 rng(13);
  const std::size_t n = 2000;
  const std::vector<double> x = series(Kind::kAutoregressive, n, rng),
                            y = series(Kind::kPeriodic, n, rng),
                            z = series(Kind::kDifference, n, rng);
  std::vector<AxisSample> xyz(n);
  for (std::size_t i = 0; i < n; ++i) xyz[i] = {static_cast<double>(i), x[i], y[i], z[i]};
  const AxesBounds b = three_sigma_bounds(Axes{3, 3, 3}, xyz);
  EXPECT_EQ(b.x.effective_samples, variance_effective_samples(x));
  EXPECT_EQ(b.y.effective_samples, variance_effective_samples(y));
  EXPECT_EQ(b.z.effective_samples, variance_effective_samples(z));
  EXPECT_NEAR(mean_effective_samples(x), n * 0.1 / 1.9, 0.5 * n * 0.1 / 1.9);
}

// The point of it: over many series, the 95 % interval holds the true 3σ (3.0 here) in
// about 95 % of them, correlated or not. Counting only N, an AR(1)'s would hold it in
// about half; by Bartlett's formula the periodic one's would hold it always, its
// interval several times too wide.
TEST(ThreeSigmaBounds, HoldTheTrueValueNineteenTimesInTwenty) {
  std::mt19937_64 rng(11);
  for (const Kind kind :
       {Kind::kWhite, Kind::kDifference, Kind::kAutoregressive, Kind::kPeriodic}) {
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
      if (kind == Kind::kPeriodic) {
        EXPECT_LT(b.upper / b.lower, 1.25);  // not Bartlett's 2
      }
    }
    const double coverage = static_cast<double>(held) / draws;
    EXPECT_GT(coverage, 0.90) << static_cast<int>(kind);
    EXPECT_LT(coverage, 0.985) << static_cast<int>(kind);
  }
}

}  // namespace
}  // namespace staracc::analysis
