// SPDX-License-Identifier: Apache-2.0
#pragma once
// A unit's health over an interval, beside its accuracy: the mounting temperature it
// ran at and the longest hole in its attitude data. The alert rules read these
// (docs/alerts.md); operators see them in the orbit result.

#include <optional>
#include <span>

#include "staracc/telemetry/samples.hpp"

namespace staracc::analysis {

struct UnitHealth {
  std::optional<double> mount_temp_min_c, mount_temp_max_c;  // none without temperatures
  std::size_t temperature_samples = 0;
  // The longest time without an attitude sample (valid or not) in [from, to), the
  // interval's ends included: the whole interval when there is none.
  double longest_gap_s = 0;
  double longest_gap_from = 0;  // where it starts
  // The share of the interval's samples used by the methods (valid, tracking, sound):
  // none when there is no sample. Set by analyze_interval, which prepares the series.
  std::optional<double> valid_share;
};

UnitHealth unit_health(std::span<const telemetry::AttitudeSample> attitude,
                       std::span<const telemetry::AuxSample> aux, double from, double to);

}  // namespace staracc::analysis
