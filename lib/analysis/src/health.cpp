#include "staracc/analysis/health.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace staracc::analysis {

UnitHealth unit_health(std::span<const AttitudeSample> attitude, std::span<const AuxSample> aux, double from,
                       double to) {
  UnitHealth h;
  for (const AuxSample& a : aux) {
    if (!a.mount_temp_c || !std::isfinite(*a.mount_temp_c)) continue;
    ++h.temperature_samples;
    h.mount_temp_min_c = std::min(h.mount_temp_min_c.value_or(*a.mount_temp_c), *a.mount_temp_c);
    h.mount_temp_max_c = std::max(h.mount_temp_max_c.value_or(*a.mount_temp_c), *a.mount_temp_c);
  }
  std::vector<double> times;
  times.reserve(attitude.size() + 2);
  times.push_back(from);
  for (const AttitudeSample& s : attitude) {
    if (std::isfinite(s.time) && s.time >= from && s.time < to) times.push_back(s.time);
  }
  times.push_back(to);
  std::sort(times.begin(), times.end());
  for (std::size_t i = 1; i < times.size(); ++i) {
    if (times[i] - times[i - 1] > h.longest_gap_s) {
      h.longest_gap_s = times[i] - times[i - 1];
      h.longest_gap_from = times[i - 1];
    }
  }
  return h;
}

}  // namespace staracc::analysis
