// SPDX-License-Identifier: Apache-2.0
#pragma once
// What an interval's figures were computed from (docs/methods.md, "Coverage"): per
// unit, the samples its nominal period expects and those received, their share and
// the longest time without one; the dual-unit samples likewise; and whether that is
// the whole span, or, if not, why not. A figure of a half-received orbit is a figure
// of half an orbit, and says so.

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "staracc/analysis/interval.hpp"

namespace staracc::analysis {

// A unit the mission has, the period it samples at (its dictionary's), and the rules
// by which its methods take a sample (flagged valid, tracking, a unit quaternion).
struct ExpectedUnit {
  std::string name;
  double period_s = 2;
  SeriesOptions series;
};

// The whole span is received when every unit, and the dual-unit samples, have at
// least `min_share` of the samples expected, at least `min_share` of those received
// usable (a span received whole but flagged invalid throughout is not an orbit's
// figures), and no gap longer than `max_gap_s`.
struct CoverageRules {
  double min_share = 0.95;
  double max_gap_s = 600;
};

struct SeriesCoverage {
  std::string name;  // the unit's, or "dual"
  std::size_t expected = 0, received = 0;
  std::size_t usable = 0;    // received samples the methods can take (a unit's; dual: all)
  double share = 0;          // received / expected, at most 1; 0 when none is expected
  double longest_gap_s = 0;  // the longest time without a sample, the ends included
  double longest_gap_from = 0;
};

struct IntervalCoverage {
  double from = 0, to = 0;
  std::vector<SeriesCoverage> units;
  std::optional<SeriesCoverage> dual;   // none for a mission without dual-unit packets
  std::vector<std::string> shortfalls;  // why it is not the whole span; empty when it is
  bool complete() const { return shortfalls.empty(); }
};

// The coverage of [from, to) by `input`'s samples, for the units `expected` names (a
// unit without a sample in `input` has received none).
IntervalCoverage interval_coverage(const IntervalInput& input, double from, double to,
                                   std::span<const ExpectedUnit> expected,
                                   std::optional<double> dual_period_s,
                                   const CoverageRules& rules = {});

}  // namespace staracc::analysis
