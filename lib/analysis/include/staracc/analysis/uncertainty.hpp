// SPDX-License-Identifier: Apache-2.0
#pragma once
// How sure a 3σ figure is: its 95 % interval and the effective number of independent
// samples it rests on (docs/methods.md "Uncertainty"). A 3σ is a sample standard
// deviation; the samples of a figure's series are correlated (an epoch difference
// shares a sample with the next, a window's residuals share its fit, a slow error
// spans minutes), so its interval is the χ² one with the number of degrees of freedom
// that the series' correlation leaves, not its count.

#include <cstddef>
#include <span>

#include "staracc/analysis/figures.hpp"

namespace staracc::analysis {

// The standard normal's 0.975 quantile: a figure ± kZ95·σ is its 95 % interval by the
// normal approximation (LSFE's square, the orbit term's amplitude).
inline constexpr double kZ95 = 1.959963984540054;

// A 95 % interval of a figure, in its unit.
struct Bounds {
  double lower = 0, upper = 0;
  // The effective number of independent samples of the variance the figure is the
  // square root of: the count for white noise, fewer where the series is correlated.
  double effective_samples = 0;
};

struct AxesBounds {
  Bounds x, y, z;
};

// The effective number of independent samples of a series' variance: the larger of
// two estimates that agree on a stationary Gaussian series and are each misled by
// one kind of structure that an orbit's truth holds fixed (docs/methods.md
// "Uncertainty"):
// - Bartlett's N / (1 + 2 Σ_{k=1}^{K} ρ_k²), ρ_k the sample autocorrelation at lag k
//   about the series' mean, K the last lag before ten in a row lie within the noise
//   band ±2/√N (at most N/4). It takes a periodic error (a field-of-view error in the
//   window's residuals) for a lasting correlation: 1.5 % of N for a sine of 20 samples'
//   period, whose sample variance hardly varies.
// - 2·v²/var(v̂), var(v̂) from overlapping batch means of the squared deviations in
//   batches of √N, lugsail-corrected. It takes a noise level that varies slowly (the
//   star count's swing) for a lasting correlation of the squares.
// Between 1 and N; N for fewer than 3 values or a constant series.
double variance_effective_samples(std::span<const double> values);

// The effective number of independent samples of a series' mean (Bartlett's),
// N / (1 + 2 Σ_{k=1}^{K} ρ_k), ρ_k the sample autocorrelation at lag k about the mean
// and K the last lag before ten in a row lie within the noise band ±2/√N (at most N/4): what a
// regression on a regressor slow against the series' correlation (the orbit term's cos u, sin u)
// has to go on. Between 1 and N.
double mean_effective_samples(std::span<const double> values);

// The 95 % interval of a 3σ figure estimated from a series of `effective_samples`:
// 3σ·sqrt(ν / χ²_{0.975, ν}) to 3σ·sqrt(ν / χ²_{0.025, ν}), ν = effective_samples − 1
// (at least 1).
Bounds three_sigma_bounds(double three_sigma, double effective_samples);

// The bounds of each axis' 3σ of a series of axis values (`three_sigma` its 3σ,
// the pooled series as three_sigma() took it).
AxesBounds three_sigma_bounds(const Axes& three_sigma, std::span<const AxisSample> series);

// Bounds scaled by a constant (nea_white = nea / √2 is nea's interval scaled).
Bounds scaled(const Bounds& b, double factor);
AxesBounds scaled(const AxesBounds& b, double factor);

// The p-quantile of the χ² distribution with `dof` degrees of freedom (0 < p < 1,
// dof > 0): from the regularized incomplete gamma function below 200 degrees of
// freedom (to 1e-12), by Wilson–Hilferty from 200 (to 3e-5, finer above).
double chi_square_quantile(double p, double dof);

}  // namespace staracc::analysis
