// SPDX-License-Identifier: Apache-2.0
#include "staracc/analysis/health.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace staracc::analysis {

UnitHealth unit_health(std::span<const telemetry::AttitudeSample> attitude,
                       std::span<const telemetry::AuxSample> aux, double from, double to) {
  UnitHealth h;
  for (const telemetry::AuxSample& a : aux) {
    if (!a.mount_temp_c || !std::isfinite(*a.mount_temp_c)) continue;
    ++h.temperature_samples;
    h.mount_temp_min_c = std::min(h.mount_temp_min_c.value_or(*a.mount_temp_c), *a.mount_temp_c);
    h.mount_temp_max_c = std::max(h.mount_temp_max_c.value_or(*a.mount_temp_c), *a.mount_temp_c);
  }
  // Telemetry arrives in time order, so the samples are usually read as they are;
  // anything else is sorted first.
  auto inside = [&](const telemetry::AttitudeSample& s) {
    return std::isfinite(s.time) && s.time >= from && s.time < to;
  };
  const bool as_they_are =
      std::all_of(attitude.begin(), attitude.end(), inside) &&
      std::is_sorted(attitude.begin(), attitude.end(),
                     [](const telemetry::AttitudeSample& a, const telemetry::AttitudeSample& b) {
                       return a.time < b.time;
                     });
  std::vector<double> sorted;
  if (!as_they_are) {
    for (const telemetry::AttitudeSample& s : attitude) {
      if (inside(s)) sorted.push_back(s.time);
    }
    std::sort(sorted.begin(), sorted.end());
  }
  const std::size_t n = as_they_are ? attitude.size() : sorted.size();
  double previous = from;
  for (std::size_t i = 0; i <= n; ++i) {
    const double t = i == n ? to : as_they_are ? attitude[i].time : sorted[i];
    if (t - previous > h.longest_gap_s) {
      h.longest_gap_s = t - previous;
      h.longest_gap_from = previous;
    }
    previous = t;
  }
  return h;
}

}  // namespace staracc::analysis
