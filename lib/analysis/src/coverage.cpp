// SPDX-License-Identifier: Apache-2.0
#include "staracc/analysis/coverage.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "staracc/core/time.hpp"

namespace staracc::analysis {
namespace {

// Whether a unit's methods take the sample (prepare_series's rule; a duplicate time is
// the store's to remove). Every dual sample counts.
bool usable(const telemetry::AttitudeSample& s, const SeriesOptions* o) {
  return o == nullptr || !exclusion_of(s, *o);
}
bool usable(const telemetry::DualSample& /*s*/, const SeriesOptions* /*o*/) { return true; }

// The coverage of [from, to) by sample times (sorted), at one sample per period.
template <class Samples>
SeriesCoverage series_coverage(const std::string& name, const Samples& samples, double from,
                               double to, double period_s, const SeriesOptions* series) {
  SeriesCoverage c;
  c.name = name;
  c.expected = static_cast<std::size_t>(std::max(0.0, std::floor((to - from) / period_s + 0.5)));
  double last = from;
  c.longest_gap_from = from;
  for (const auto& s : samples) {
    if (!(s.time >= from && s.time < to)) continue;
    ++c.received;
    if (usable(s, series)) ++c.usable;
    if (s.time - last > c.longest_gap_s) {
      c.longest_gap_s = s.time - last;
      c.longest_gap_from = last;
    }
    last = s.time;
  }
  if (to - last > c.longest_gap_s) {
    c.longest_gap_s = to - last;
    c.longest_gap_from = last;
  }
  c.share = c.expected == 0
                ? 0
                : std::min(1.0, static_cast<double>(c.received) / static_cast<double>(c.expected));
  return c;
}

std::string percent(double share) {
  char b[16];
  std::snprintf(b, sizeof b, "%.1f %%", 100 * share);
  return b;
}

// Why this series is short of the whole span, by `rules`: nothing when it is not.
void add_shortfalls(const SeriesCoverage& c, const CoverageRules& rules,
                    std::vector<std::string>& out) {
  if (c.share < rules.min_share) {
    out.push_back(c.name + ": " + std::to_string(c.received) + " of " + std::to_string(c.expected) +
                  " samples (" + percent(c.share) + "), below " + percent(rules.min_share));
  } else if (const double usable_share = static_cast<double>(c.usable) /
                                         static_cast<double>(std::max<std::size_t>(1, c.received));
             usable_share < rules.min_share) {
    // Received, but not usable: said only where the samples themselves are not short.
    out.push_back(c.name + ": " + std::to_string(c.usable) + " of " + std::to_string(c.received) +
                  " samples received usable (" + percent(usable_share) + "), below " +
                  percent(rules.min_share) +
                  ": the others are flagged invalid, not tracking or not a unit quaternion");
  }
  if (c.longest_gap_s > rules.max_gap_s) {
    out.push_back(c.name + ": no sample for " +
                  std::to_string(static_cast<long long>(std::lround(c.longest_gap_s))) +
                  " s from " + format_iso8601(c.longest_gap_from) + ", over " +
                  std::to_string(static_cast<long long>(std::lround(rules.max_gap_s))) + " s");
  }
}

}  // namespace

IntervalCoverage interval_coverage(const IntervalInput& input, double from, double to,
                                   std::span<const ExpectedUnit> expected,
                                   std::optional<double> dual_period_s,
                                   const CoverageRules& rules) {
  IntervalCoverage out;
  out.from = from;
  out.to = to;
  static const std::vector<telemetry::AttitudeSample> kNone;
  for (const ExpectedUnit& u : expected) {
    const auto it = std::find_if(input.units.begin(), input.units.end(),
                                 [&](const UnitInput& in) { return in.name == u.name; });
    out.units.push_back(series_coverage(u.name, it == input.units.end() ? kNone : it->attitude,
                                        from, to, u.period_s, &u.series));
    add_shortfalls(out.units.back(), rules, out.shortfalls);
  }
  if (dual_period_s) {
    out.dual = series_coverage("dual", input.dual, from, to, *dual_period_s, nullptr);
    add_shortfalls(*out.dual, rules, out.shortfalls);
  }
  return out;
}

}  // namespace staracc::analysis
