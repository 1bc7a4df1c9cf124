// SPDX-License-Identifier: Apache-2.0
#include "staracc/analysis/series.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace staracc::analysis {

std::size_t PreparedSeries::sample_count() const {
  std::size_t n = 0;
  for (const Segment& s : segments) n += s.size();
  return n;
}

bool is_usable_quaternion(const attitude::Quaternion& q, double tolerance) {
  if (!attitude::is_finite(q)) return false;
  return std::abs(attitude::norm(q) - 1.0) <= tolerance;
}

std::optional<Exclusion> exclusion_of(const telemetry::AttitudeSample& s,
                                      const SeriesOptions& options) {
  if (!s.valid) return Exclusion::kInvalidFlag;
  if (!options.tracking_modes.test(s.mode)) return Exclusion::kNotTracking;
  if (!std::isfinite(s.time) || !is_usable_quaternion(s.q, options.norm_tolerance))
    return Exclusion::kBadQuaternion;
  return std::nullopt;
}

PreparedSeries prepare_series(std::span<const telemetry::AttitudeSample> samples,
                              const SeriesOptions& options) {
  PreparedSeries out;
  out.counts.input = samples.size();

  const double max_step = options.gap_factor * options.nominal_period_s;
  Segment current;
  auto close_segment = [&] {
    if (current.t.empty()) return;
    attitude::make_sign_continuous(current.q);
    out.segments.push_back(std::move(current));
    current = Segment{};
  };
  auto take = [&](const telemetry::AttitudeSample& s) {
    if (const auto why = exclusion_of(s, options)) {
      switch (*why) {
        case Exclusion::kInvalidFlag:
          ++out.counts.invalid_flag;
          break;
        case Exclusion::kNotTracking:
          ++out.counts.not_tracking;
          break;
        case Exclusion::kBadQuaternion:
          ++out.counts.bad_quaternion;
          break;
      }
      return;
    }
    if (!current.t.empty()) {
      const double step = s.time - current.t.back();
      if (step == 0.0) {
        ++out.counts.duplicate_time;
        return;
      }
      if (step > max_step) close_segment();
    }
    current.t.push_back(s.time);
    current.q.push_back(attitude::normalized(s.q));
  };

  // In time order; stable, so that of two samples with one time the first received is
  // kept. Telemetry mostly arrives in order, and checking is far cheaper than sorting.
  // A NaN time sorts first (and is then refused), since a NaN compared with anything
  // is false both ways and would let disordered input pass for sorted.
  const auto key = [](double t) {
    return std::isnan(t) ? -std::numeric_limits<double>::infinity() : t;
  };
  const auto by_time = [&](const telemetry::AttitudeSample& a, const telemetry::AttitudeSample& b) {
    return key(a.time) < key(b.time);
  };
  if (std::is_sorted(samples.begin(), samples.end(), by_time)) {
    for (const telemetry::AttitudeSample& s : samples) take(s);
  } else {
    std::vector<std::size_t> order(samples.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t l, std::size_t r) { return by_time(samples[l], samples[r]); });
    for (std::size_t i : order) take(samples[i]);
  }
  close_segment();
  out.counts.used = out.sample_count();
  return out;
}

}  // namespace staracc::analysis
