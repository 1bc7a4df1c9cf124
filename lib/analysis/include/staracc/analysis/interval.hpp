// SPDX-License-Identifier: Apache-2.0
#pragma once
// The full analysis of one time interval: every method for each unit and the
// inter-boresight angle of the pair. The per-orbit jobs and `staracc analyze` both
// call this; the result shape is the one documented in docs/methods.md.

#include <bitset>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "staracc/analysis/boresight_angle.hpp"
#include "staracc/analysis/health.hpp"
#include "staracc/analysis/nea.hpp"
#include "staracc/analysis/relative.hpp"
#include "staracc/analysis/series.hpp"
#include "staracc/analysis/stars.hpp"
#include "staracc/analysis/total_error.hpp"

namespace staracc::analysis {

// A unit's own sampling: its nominal period (the gap rule of METHODS §1, the NEA grid
// of §2 step 1), its sliding window (§3, W = window duration / period) and the modes
// that mean tracking.
struct UnitTiming {
  double period_s = 2.0;
  std::size_t window = 80;
  std::bitset<256> tracking_modes;
};

struct MethodOptions {
  SeriesOptions series;
  NeaOptions nea;
  TotalOptions total;
  AngleOptions angle;
  StarOptions stars;
  RelativeOptions relative;
  // Per unit name; a unit not named here uses series, nea and total as they are.
  std::map<std::string, UnitTiming> units;

  // The options of one unit: these, with its timing.
  MethodOptions for_unit(const std::string& name) const;
};

struct UnitInput {
  std::string name;
  std::vector<telemetry::AttitudeSample> attitude;
  std::vector<telemetry::AuxSample> aux;
};

struct IntervalInput {
  // [from, to): samples outside are left out. Unset, the extent of the data.
  std::optional<double> from, to;
  std::vector<UnitInput> units;  // any number; unit A and B are named below
  std::vector<telemetry::DualSample> dual;
  std::string unit_a = "APS", unit_b = "CCD";
};

struct UnitResult {
  std::string name;
  std::size_t samples = 0;  // in the interval
  PreparationCounts preparation;
  std::size_t segments = 0;
  NeaResult nea;
  TotalResult total;
  Outcome lsfe_outcome;
  Axes lsfe;
  AxesBounds lsfe_bounds;        // its 95 % interval; a lower bound of 0: not shown above 0
  CorrectedLsfe lsfe_corrected;  // beside the paper's, which it does not change
  std::optional<double> sky_rate_deg_s;
  StarStatistics stars;
  UnitHealth health;
};

struct IntervalResult {
  double from = 0, to = 0;
  std::vector<UnitResult> units;
  std::string unit_a, unit_b;  // the pair the angle is of
  AngleResult angle;
  RelativeResult relative;  // METHODS §7, of the pair
  MethodOptions options;    // the parameters the figures were made with
};

// Every method on the interval. The units' own methods (METHODS §2, §3, §6) are
// independent of each other: with `unit_threads` above 1 they run on that many threads
// at once (the calling one included), for a job whose figures are wanted soonest on a
// machine with a core to spare. The result is the same whatever the count.
IntervalResult analyze_interval(const IntervalInput& input, const MethodOptions& options = {},
                                std::size_t unit_threads = 1);

}  // namespace staracc::analysis
