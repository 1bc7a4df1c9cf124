#pragma once
// /api/v1/orbits/{n}/series: the series behind an orbit's figures, for plotting,
// computed from the store by the job's engine on the job's samples:
//
//   kind=attitude      unit's quaternion q0..q3 (ICD §4.1), as stored
//   kind=nea           unit's NEA increments per axis (METHODS §2 steps 3–5), arcsec
//   kind=residuals     unit's sliding-window residuals per axis (METHODS §3), arcsec
//   kind=stars         unit's detected, guide and attitude star counts and gray value
//   kind=temperatures  unit's mounting and detector temperatures, °C
//   kind=relative      the pair's relative residuals δ (METHODS §7 step 5), arcsec
//
// Each as times and named columns, cut to max_points by min/max decimation.

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "query.hpp"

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

Response orbit_series(std::uint32_t orbit, const Query& q, ServiceView& s);

}  // namespace staracc::api
