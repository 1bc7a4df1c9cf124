#include "staracc/analysis/series.hpp"

#include <algorithm>
#include <cmath>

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

PreparedSeries prepare_series(std::span<const AttitudeSample> samples,
                              const SeriesOptions& options) {
  PreparedSeries out;
  out.counts.input = samples.size();

  std::vector<AttitudeSample> kept;
  kept.reserve(samples.size());
  for (const AttitudeSample& s : samples) {
    if (!s.valid) {
      ++out.counts.invalid_flag;
    } else if (s.mode != static_cast<std::uint8_t>(Mode::kTracking)) {
      ++out.counts.not_tracking;
    } else if (!std::isfinite(s.time) || !is_usable_quaternion(s.q, options.norm_tolerance)) {
      ++out.counts.bad_quaternion;
    } else {
      kept.push_back(s);
    }
  }
  // Stable, so that of two samples with one time the first received is kept. Telemetry
  // mostly arrives in order, and the check is far cheaper than the sort.
  const auto by_time = [](const AttitudeSample& a, const AttitudeSample& b) { return a.time < b.time; };
  if (!std::is_sorted(kept.begin(), kept.end(), by_time)) {
    std::stable_sort(kept.begin(), kept.end(), by_time);
  }

  const double max_step = options.gap_factor * options.nominal_period_s;
  Segment current;
  auto close_segment = [&] {
    if (current.t.empty()) return;
    attitude::make_sign_continuous(current.q);
    out.segments.push_back(std::move(current));
    current = Segment{};
  };
  for (const AttitudeSample& s : kept) {
    if (!current.t.empty()) {
      const double step = s.time - current.t.back();
      if (step == 0.0) {
        ++out.counts.duplicate_time;
        continue;
      }
      if (step > max_step) close_segment();
    }
    current.t.push_back(s.time);
    current.q.push_back(attitude::normalized(s.q));
  }
  close_segment();
  out.counts.used = out.sample_count();
  return out;
}

}  // namespace staracc::analysis
