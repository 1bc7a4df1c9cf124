// SPDX-License-Identifier: Apache-2.0
#pragma once
// /api/v1/orbits/{n}/series: the series behind an orbit's figures, for plotting,
// computed from the store by the job's engine on the job's samples. `kind` lists one
// or more of
//
//   attitude      per unit: quaternion q0..q3 (ICD §4.1) as stored, and the valid flag
//   nea           per unit: NEA increments per axis (METHODS §2 steps 3–5), arcsec
//   residuals     per unit: sliding-window residuals per axis (METHODS §3), arcsec
//   stars         per unit: detected, guide and attitude star counts and gray value
//   temperatures  per unit: mounting and detector temperatures, °C
//   angle         of the pair: the inter-boresight angle, raw and aligned (METHODS §4),
//                 arcsec from the nominal angle (paper Fig. 4)
//   relative      of the pair: the relative residuals δ (METHODS §7 step 5), arcsec
//
// and `unit` the units of the per-unit kinds (default: every unit in the orbit). The
// orbit is loaded once for all of them, so a page asks once. Each series has its
// times, the argument of latitude at each (paper Fig. 2's other axis) and named
// columns, cut to max_points by min/max decimation.

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "query.hpp"
#include "staracc/analysis/boresight_angle.hpp"
#include "staracc/store/orbits.hpp"
#include "staracc/telemetry/samples.hpp"

namespace staracc::api {

// Times and named columns of the same length; NaN is a missing value (null in JSON).
struct SeriesColumns {
  std::vector<double> time;
  std::vector<std::pair<std::string, std::vector<double>>> columns;
};

// The indices of the samples kept when a series is cut to at most `max_points`: in
// each of max_points / (2 × columns) buckets of consecutive samples, those holding the
// bucket's minimum and maximum of each column (a spike stays visible), in order. All
// of them when there are max_points or fewer.
std::vector<std::size_t> min_max_decimation(const SeriesColumns& series, std::size_t max_points);

// The argument of latitude at any time of an interval, for plotting a series against
// it (paper Fig. 2): linear between the dual-unit samples' u, unwrapped with the
// nominal rate (so a data gap cannot slip a turn) and continued at that rate past the
// first and last; where there are none, METHODS §5's clock from the node time. It
// rises through the interval without wrapping; with the clock, from [0, 360) at
// `from`, the interval's start.
class ArgumentOfLatitude {
 public:
  ArgumentOfLatitude(const std::vector<telemetry::DualSample>& dual,
                     const analysis::AngleOptions& clock, double from);
  double at(double t) const;

 private:
  double period_s_, node_unix_;
  std::vector<double> time_, u_;
};

// One orbit's series (GET /api/v1/orbits/{orbit}/series).
Response orbit_series(const store::OrbitRecord& orbit, const Query& q, ServiceView& s);

}  // namespace staracc::api
