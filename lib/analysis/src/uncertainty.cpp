// SPDX-License-Identifier: Apache-2.0
#include "staracc/analysis/uncertainty.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <optional>
#include <unsupported/Eigen/FFT>
#include <utility>
#include <vector>

#include "staracc/core/ensure.hpp"

namespace staracc::analysis {
namespace {

// The regularized lower incomplete gamma function P(a, x): its series where it
// converges fast (x < a + 1), else 1 − Q by Q's continued fraction, evaluated by the
// modified Lentz method (Abramowitz & Stegun 6.5.29 and 6.5.31).
double gamma_p(double a, double x) {
  if (x <= 0) return 0;
  const double log_prefactor = -x + a * std::log(x) - std::lgamma(a);
  if (x < a + 1) {
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 100000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-16) break;
    }
    return std::min(1.0, sum * std::exp(log_prefactor));
  }
  constexpr double kTiny = 1e-300;
  double b = x + 1 - a, c = 1 / kTiny, d = 1 / b, h = d;
  for (int i = 1; i < 100000; ++i) {
    const double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1 / d;
    const double step = d * c;
    h *= step;
    if (std::abs(step - 1) < 1e-16) break;
  }
  return std::max(0.0, 1 - std::exp(log_prefactor) * h);
}

// The least size from `at_least` whose only prime factors are 2, 3 and 5: the radices
// the FFT is fastest in.
std::size_t smooth_size(std::size_t at_least) {
  for (std::size_t size = std::max<std::size_t>(2, at_least);; ++size) {
    std::size_t r = size;
    for (const std::size_t p : {std::size_t{2}, std::size_t{3}, std::size_t{5}}) {
      while (r % p == 0) r /= p;
    }
    if (r == 1 && size % 2 == 0) return size;
  }
}

// One FFT plan cache per thread (a plan costs more to make than a transform): for
// complex series, and for real ones by their half spectrum.
Eigen::FFT<double>& thread_fft() {
  thread_local Eigen::FFT<double> fft;
  return fft;
}
Eigen::FFT<double>& thread_real_fft() {
  thread_local Eigen::FFT<double> fft = [] {
    Eigen::FFT<double> f;
    f.SetFlag(Eigen::FFT<double>::HalfSpectrum);
    return f;
  }();
  return fft;
}

// One real series' autocovariances as autocovariance_by_fft gives them.
std::vector<double> real_autocovariance_by_fft(std::span<const double> a, std::size_t max_lag) {
  const std::size_t n = a.size();
  const std::size_t size = smooth_size(n + max_lag + 1);
  std::vector<double> padded(size, 0.0), lags;
  std::copy(a.begin(), a.end(), padded.begin());
  std::vector<std::complex<double>> spectrum;
  Eigen::FFT<double>& fft = thread_real_fft();
  fft.fwd(spectrum, padded);
  for (auto& c : spectrum) c = std::norm(c);
  fft.inv(lags, spectrum, static_cast<Eigen::Index>(size));
  lags.resize(max_lag + 1);
  for (double& c : lags) c /= static_cast<double>(n);
  return lags;
}

// The sample autocovariances (divisor N) of one or two centred series of equal length
// at lags 0..max_lag, through the FFT zero-padded to at least N + max_lag (so that no
// lag up to max_lag wraps around). Two series go through one complex transform each
// way, as its real and imaginary parts: a's spectrum is (Z_k + conj Z_{M−k}) / 2, b's
// (Z_k − conj Z_{M−k}) / 2i, and the inverse of |A|² + i|B|² has a's autocovariances
// in its real part and b's in its imaginary part.
std::array<std::vector<double>, 2> autocovariance_by_fft(std::span<const double> a,
                                                         std::span<const double> b,
                                                         std::size_t max_lag) {
  if (b.empty()) return {real_autocovariance_by_fft(a, max_lag), {}};
  const std::size_t n = a.size();
  const std::size_t size = smooth_size(n + max_lag + 1);
  std::vector<std::complex<double>> z(size), spectrum, lags;
  for (std::size_t i = 0; i < n; ++i) z[i] = {a[i], b[i]};
  Eigen::FFT<double>& fft = thread_fft();
  fft.fwd(spectrum, z);
  for (std::size_t k = 0; k < size; ++k) {
    const std::complex<double> zk = spectrum[k], zm = std::conj(spectrum[(size - k) % size]);
    const double pa = std::norm(0.5 * (zk + zm)), pb = std::norm(0.5 * (zk - zm));
    z[k] = {pa, pb};
  }
  fft.inv(lags, z);  // scaled by 1/size: Σ_i x_i x_{i+k}
  std::array<std::vector<double>, 2> out{std::vector<double>(max_lag + 1),
                                         std::vector<double>(max_lag + 1)};
  for (std::size_t k = 0; k <= max_lag; ++k) {
    out[0][k] = lags[k].real() / static_cast<double>(n);
    out[1][k] = lags[k].imag() / static_cast<double>(n);
  }
  return out;
}

// Autocovariance at a lag, directly, in single precision: N operations, whose 1e-7 is
// far below what a count of effective samples needs, at twice double's speed.
double direct_autocovariance(std::span<const float> v, std::size_t k) {
  const auto n = static_cast<Eigen::Index>(v.size()), lag = static_cast<Eigen::Index>(k);
  const Eigen::Map<const Eigen::VectorXf> x(v.data(), n);
  return static_cast<double>(x.head(n - lag).dot(x.tail(n - lag))) / static_cast<double>(n);
}

// Lags worked out one by one before all of them are made at once by the FFT.
constexpr std::size_t kDirectLags = 64;

// What the effective samples are of: a series' variance (Σ ρ_k²) or its mean (Σ ρ_k).
enum class Of { kVariance, kMean };

// The effective samples of a series of n values by Bartlett's sum over the
// autocovariances `c(k)`; nothing where `all` is false and the sum would need lags
// past kDirectLags, or the correlation lasts (most of the first 16 lags outside the
// noise band): those are then given all at once. Lags inside the band ±2/√N are
// counted only once a later lag leaves it again: a correlation that comes back (a
// periodic error's) counts, the noise after the last one does not.
template <class Lag>
std::optional<double> bartlett(std::size_t n, Lag c, bool all, Of of) {
  const double c0 = c(0);
  if (!(c0 > 0)) return static_cast<double>(n);
  const std::size_t max_lag = std::max<std::size_t>(1, n / 4);
  const double band = 2.0 / std::sqrt(static_cast<double>(n));
  double sum = 0, pending = 0;
  int quiet = 0, outside = 0;
  for (std::size_t k = 1; k <= max_lag; ++k) {
    if (!all && (k == kDirectLags || (k == 16 && outside >= 12))) return std::nullopt;
    const double rho = c(k) / c0;
    const double term = of == Of::kVariance ? rho * rho : rho;
    if (std::abs(rho) < band) {
      pending += term;
      if (++quiet == 10) break;
    } else {
      ++outside;
      sum += pending + term;
      pending = 0;
      quiet = 0;
    }
  }
  // A sum of ρ_k below 0 (a mean's, of a series whose correlation alternates) would
  // claim more than N independent samples: N is the most counted.
  return std::clamp(static_cast<double>(n) / std::max(1.0, 1 + 2 * sum), 1.0,
                    static_cast<double>(n));
}

// A series less its mean, in double (for the FFT) and single precision (direct).
struct Centred {
  explicit Centred(std::span<const double> values) : d(values.begin(), values.end()) {
    double m = 0;
    for (double x : d) m += x;
    m /= static_cast<double>(d.size());
    for (double& x : d) x -= m;
    f.assign(d.begin(), d.end());
  }
  std::vector<double> d;
  std::vector<float> f;
};

// The effective samples of each of up to three series of one length: each lag by lag
// where that is enough, the rest by the FFT, two to a transform.
std::vector<double> effective_samples_of(const std::vector<std::span<const double>>& series,
                                         Of of = Of::kVariance) {
  std::vector<double> out(series.size(), 0);
  std::vector<Centred> centred;
  std::vector<std::size_t> lasting;
  for (std::size_t i = 0; i < series.size(); ++i) {
    const std::size_t n = series[i].size();
    centred.emplace_back(series[i]);
    if (n < 3) {
      out[i] = static_cast<double>(n);
      continue;
    }
    const std::vector<float>& f = centred.back().f;
    const auto r = bartlett(
        n, [&f](std::size_t k) { return direct_autocovariance(f, k); }, false, of);
    if (r) {
      out[i] = *r;
    } else {
      lasting.push_back(i);
    }
  }
  for (std::size_t at = 0; at < lasting.size(); at += 2) {
    const std::size_t i = lasting[at];
    const bool pair = at + 1 < lasting.size();
    const std::size_t n = series[i].size(), max_lag = std::max<std::size_t>(1, n / 4);
    const auto lags = autocovariance_by_fft(
        centred[i].d,
        pair ? std::span<const double>(centred[lasting[at + 1]].d) : std::span<const double>(),
        max_lag);
    for (std::size_t which = 0; which < (pair ? 2U : 1U); ++which) {
      const std::vector<double>& c = lags[which];
      out[lasting[at + which]] = *bartlett(
          n, [&c](std::size_t k) { return c[k]; }, true, of);
    }
  }
  return out;
}

// √n, at least 2 (so that half of it is a batch) and below n.
std::size_t batch_size(std::size_t n) {
  return std::clamp<std::size_t>(
      static_cast<std::size_t>(std::lround(std::sqrt(static_cast<double>(n)))), 2, n - 1);
}

// σ̂² of overlapping batch means of `y` in batches of b: n·b / ((n − b)(n − b + 1)) ·
// Σ_j (Ȳ_j − ȳ)² over the n − b + 1 batches.
double overlapping_batch_means(const std::vector<double>& y, double mean_y, std::size_t b) {
  const std::size_t n = y.size();
  double window = 0;
  for (std::size_t i = 0; i < b; ++i) window += y[i];
  double spread = 0;
  const double inv_b = 1.0 / static_cast<double>(b);
  for (std::size_t j = 0;; ++j) {
    const double e = window * inv_b - mean_y;
    spread += e * e;
    if (j + b == n) break;
    window += y[j + b] - y[j];
  }
  const auto nd = static_cast<double>(n), bd = static_cast<double>(b);
  return nd * bd / ((nd - bd) * (nd - bd + 1)) * spread;
}

// The effective samples of the variance of the values v(0..n−1) by batch means
// (docs/methods.md "Uncertainty", step 1): the squared deviations y_i = (v_i − v̄)² have
// the sample variance as their mean, and the overlapping batch means of y estimate
// that mean's variance whatever y's correlation (Flegal & Jones 2010, Ann. Statist.
// 38:1034), lugsail-corrected: var(ȳ) ≈ σ̂²/n. N_eff = 2ȳ²/var(ȳ) is the count a
// Gaussian white series of that variance would need for the same spread: n for white
// noise, Bartlett's count for a correlated Gaussian series, and near n for a periodic
// error much faster than a batch. Between 1 and n.
double batch_means_effective_samples(std::span<const double> v) {
  const std::size_t n = v.size();
  if (n < 3) return static_cast<double>(n);
  double m = 0;
  for (std::size_t i = 0; i < n; ++i) m += v[i];
  m /= static_cast<double>(n);
  thread_local std::vector<double> y;
  y.resize(n);
  double mean_y = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = v[i] - m;
    y[i] = d * d;
    mean_y += y[i];
  }
  mean_y /= static_cast<double>(n);
  if (!(mean_y > 0)) return static_cast<double>(n);
  const auto nd = static_cast<double>(n);
  // The lugsail combination 2·σ̂²(b) − σ̂²(b/2) (Vats & Flegal 2022, J. Comput. Graph.
  // Statist. 31:1): batch means are low by about c/b for a correlation c, which this
  // cancels, so a strongly correlated series is not counted as more samples than it
  // is (an AR(1) of 0.9 over 1,400 values, batch means alone: 91–92 % coverage, 89–91 %
  // without).
  const std::size_t b = batch_size(n);
  const double plain = overlapping_batch_means(y, mean_y, b);
  double long_run = 2 * plain - overlapping_batch_means(y, mean_y, b / 2);
  if (!(long_run > 0)) long_run = plain;  // the half batches spread more than twice: noise
  if (!(long_run > 0)) return nd;
  return std::clamp(2 * mean_y * mean_y * nd / long_run, 1.0, nd);
}

// The count of a series' variance: the larger of Bartlett's (`bartlett`) and batch
// means' (uncertainty.hpp says why).
double larger_count(double bartlett, std::span<const double> values) {
  return std::max(bartlett, batch_means_effective_samples(values));
}

// The standard normal's p-quantile by bisection on erfc; the last few asked are kept
// (the intervals ask for the same two again and again).
double normal_quantile(double p) {
  thread_local std::array<std::pair<double, double>, 4> kept{};
  thread_local std::size_t next = 0;
  for (const auto& [q, z] : kept) {
    if (q == p) return z;
  }
  double lo = -40, hi = 40;
  for (int i = 0; i < 100 && hi - lo > 1e-15; ++i) {
    const double z = 0.5 * (lo + hi);
    (0.5 * std::erfc(-z / std::sqrt(2.0)) < p ? lo : hi) = z;
  }
  const double z = 0.5 * (lo + hi);
  kept[next++ % kept.size()] = {p, z};
  return z;
}

// The χ² density, the derivative of P(dof/2, x/2) in x.
double chi_square_density(double x, double dof) {
  const double a = dof / 2;
  return std::exp((a - 1) * std::log(x / 2) - x / 2 - std::lgamma(a)) / 2;
}

}  // namespace

double variance_effective_samples(std::span<const double> values) {
  return larger_count(effective_samples_of({values}).front(), values);
}

double mean_effective_samples(std::span<const double> values) {
  return effective_samples_of({values}, Of::kMean).front();
}

// Newton's method on P(dof/2, x/2) = p from the Wilson–Hilferty approximation (a few
// steps to full precision), bisection where a step would leave the bracket. From 200
// degrees of freedom Wilson–Hilferty alone (Abramowitz & Stegun 26.4.17) is within
// 3e-5 of the quantile, less the more there are: a hundred times finer than the two
// decimals a figure's interval is read to.
double chi_square_quantile(double p, double dof) {
  STARACC_ENSURE(p > 0 && p < 1 && dof > 0, "chi_square_quantile of p outside (0, 1) or dof <= 0");
  const double z = normal_quantile(p), h = 2 / (9 * dof);
  double x = dof * std::pow(std::max(0.01, 1 - h + z * std::sqrt(h)), 3);
  if (dof >= 200) return x;
  const double a = dof / 2;
  double lo = 0, hi = std::max(1.0, dof);
  while (gamma_p(a, hi / 2) < p) hi *= 2;
  if (!(x > lo && x < hi)) x = 0.5 * (lo + hi);
  for (int i = 0; i < 100; ++i) {
    const double f = gamma_p(a, x / 2) - p;
    (f < 0 ? lo : hi) = x;
    if (std::abs(f) < 1e-13 || hi - lo < 1e-12 * hi) break;
    double next = x - f / chi_square_density(x, dof);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    x = next;
  }
  return x;
}

Bounds three_sigma_bounds(double three_sigma, double effective_samples) {
  const double nu = std::max(1.0, effective_samples - 1);
  return {three_sigma * std::sqrt(nu / chi_square_quantile(0.975, nu)),
          three_sigma * std::sqrt(nu / chi_square_quantile(0.025, nu)), effective_samples};
}

AxesBounds three_sigma_bounds(const Axes& three_sigma, std::span<const AxisSample> series) {
  std::vector<double> x, y, z;
  x.reserve(series.size());
  y.reserve(series.size());
  z.reserve(series.size());
  for (const AxisSample& s : series) {
    x.push_back(s.x);
    y.push_back(s.y);
    z.push_back(s.z);
  }
  const std::vector<double> n = effective_samples_of({x, y, z});
  return {three_sigma_bounds(three_sigma.x, larger_count(n[0], x)),
          three_sigma_bounds(three_sigma.y, larger_count(n[1], y)),
          three_sigma_bounds(three_sigma.z, larger_count(n[2], z))};
}

Bounds scaled(const Bounds& b, double factor) {
  return {b.lower * factor, b.upper * factor, b.effective_samples};
}

AxesBounds scaled(const AxesBounds& b, double factor) {
  return {scaled(b.x, factor), scaled(b.y, factor), scaled(b.z, factor)};
}

}  // namespace staracc::analysis
