// SPDX-License-Identifier: Apache-2.0
#include "staracc/analysis/nea.hpp"

#include <algorithm>
#include <cmath>

#include "staracc/analysis/spline.hpp"
#include "staracc/attitude/rotation.hpp"

namespace staracc::analysis {
namespace {

using attitude::Quaternion;

// Appends the DC-free increments of one sequence of (grid) quaternions.
void append_increments(std::span<const double> t, std::span<const Quaternion> q,
                       std::vector<AxisSample>& out) {
  const std::size_t first = out.size();
  Axes sum;
  for (std::size_t k = 0; k + 1 < q.size(); ++k) {
    const Quaternion dq = attitude::conjugate(q[k + 1]) * q[k];  // paper eq. 2
    const attitude::SensorAngles a = attitude::sensor_angles(dq);
    AxisSample inc{t[k], a.x * kArcsecPerRad, a.y * kArcsecPerRad, a.z * kArcsecPerRad};
    sum.x += inc.x;
    sum.y += inc.y;
    sum.z += inc.z;
    out.push_back(inc);
  }
  const std::size_t n = out.size() - first;
  if (n == 0) return;
  // Step 5: the DC part is the segment's mean rate times T; removing it leaves noise.
  const double inv = 1.0 / static_cast<double>(n);
  for (std::size_t k = first; k < out.size(); ++k) {
    out[k].x -= sum.x * inv;
    out[k].y -= sum.y * inv;
    out[k].z -= sum.z * inv;
  }
}

}  // namespace

std::vector<AxisSample> nea_increments(const PreparedSeries& series, const NeaOptions& options,
                                       Coverage* coverage,
                                       std::vector<std::size_t>* segment_starts) {
  std::vector<AxisSample> out;
  if (segment_starts != nullptr) segment_starts->clear();
  Coverage cov;
  std::vector<double> grid_t;
  std::vector<Quaternion> grid_q;
  for (const Segment& seg : series.segments) {
    if (seg.size() < options.min_samples) {
      ++cov.segments_skipped;
      cov.samples_skipped += seg.size();
      continue;
    }
    ++cov.segments;
    if (segment_starts != nullptr) segment_starts->push_back(out.size());
    if (!options.resample) {
      append_increments(seg.t, seg.q, out);
      continue;
    }
    // Steps 1–2: t_k = t_first + k·T for every t_k ≤ t_last, spline, normalise.
    const QuaternionSpline spline(seg.t, seg.q);
    grid_t.clear();
    grid_q.clear();
    for (std::size_t k = 0;; ++k) {
      const double tk = seg.t.front() + static_cast<double>(k) * options.grid_period_s;
      if (tk > seg.t.back()) break;
      grid_t.push_back(tk);
      grid_q.push_back(spline(tk));
    }
    append_increments(grid_t, grid_q, out);
  }
  cov.samples = out.size();
  if (coverage != nullptr) *coverage = cov;
  return out;
}

NeaResult nea_from_increments(std::span<const AxisSample> increments, const Coverage& coverage) {
  NeaResult r;
  r.coverage = coverage;
  r.coverage.samples = increments.size();
  if (increments.size() < 2) {
    r.outcome.reason =
        "insufficient data: " + std::to_string(increments.size()) +
        " epoch differences (needs 2; segments shorter than the NEA minimum are skipped)";
    return r;
  }
  r.nea = three_sigma(increments);
  // Step 7: a difference of two independent samples has √2 times their σ.
  r.nea_white = {r.nea.x / std::numbers::sqrt2, r.nea.y / std::numbers::sqrt2,
                 r.nea.z / std::numbers::sqrt2};
  r.outcome.ok = true;
  return r;
}

void put_nea_bounds(NeaResult& r, std::span<const AxisSample> increments) {
  if (!r.outcome.ok) return;
  r.nea_bounds = three_sigma_bounds(r.nea, increments);
  r.nea_white_bounds = scaled(r.nea_bounds, 1 / std::numbers::sqrt2);
}

Axes detrended_three_sigma(std::span<const AxisSample> increments,
                           std::span<const std::size_t> segment_starts, std::size_t window,
                           AxesBounds* bounds) {
  std::vector<AxisSample> detrended(increments.begin(), increments.end());
  // Prefix sums per axis make each window's mean O(1).
  std::vector<Axes> prefix(increments.size() + 1);
  for (std::size_t i = 0; i < increments.size(); ++i) {
    prefix[i + 1] = {prefix[i].x + increments[i].x, prefix[i].y + increments[i].y,
                     prefix[i].z + increments[i].z};
  }
  for (std::size_t seg = 0; seg < segment_starts.size(); ++seg) {
    const std::size_t first = segment_starts[seg];
    const std::size_t end =
        seg + 1 < segment_starts.size() ? segment_starts[seg + 1] : increments.size();
    const std::size_t m = end - first;
    // m ≤ W: the segment mean, which nea_increments removed already.
    if (window == 0 || m <= window) continue;
    for (std::size_t k = 0; k < m; ++k) {
      const std::size_t s = std::min(k > window / 2 ? k - window / 2 : 0, m - window);
      const Axes& lo = prefix[first + s];
      const Axes& hi = prefix[first + s + window];
      const double inv = 1.0 / static_cast<double>(window);
      AxisSample& d = detrended[first + k];
      d.x -= (hi.x - lo.x) * inv;
      d.y -= (hi.y - lo.y) * inv;
      d.z -= (hi.z - lo.z) * inv;
    }
  }
  const Axes out = three_sigma(detrended);
  if (bounds != nullptr) *bounds = three_sigma_bounds(out, detrended);
  return out;
}

NeaResult noise_equivalent_angle(const PreparedSeries& series, const NeaOptions& options) {
  Coverage coverage;
  std::vector<std::size_t> starts;
  const std::vector<AxisSample> inc = nea_increments(series, options, &coverage, &starts);
  NeaResult r = nea_from_increments(inc, coverage);
  put_nea_bounds(r, inc);
  r.detrend_window = options.detrend_window;
  if (r.outcome.ok) {
    r.nea_detrended =
        detrended_three_sigma(inc, starts, options.detrend_window, &r.nea_detrended_bounds);
  }
  return r;
}

}  // namespace staracc::analysis
