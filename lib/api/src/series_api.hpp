#pragma once
// /api/v1/orbits/{n}/series: the series behind an orbit's figures, for plotting,
// computed from the store by the job's engine. The kind served so far is METHODS §7's
// relative residuals δ; the console's other series (issue 11) are to come.

#include <cstddef>
#include <span>
#include <vector>

#include "query.hpp"
#include "staracc/analysis/figures.hpp"

namespace staracc::api {

// The indices of the samples kept when `samples` is cut to at most `max_points`: in
// each of max_points / 6 buckets of consecutive samples, those holding the bucket's
// minimum and maximum of each axis (a spike stays visible), in order. All of them when
// there are max_points or fewer.
std::vector<std::size_t> min_max_decimation(std::span<const analysis::AxisSample> samples,
                                            std::size_t max_points);

Response orbit_series(std::uint32_t orbit, const Query& q, ServiceView& s);

}  // namespace staracc::api
