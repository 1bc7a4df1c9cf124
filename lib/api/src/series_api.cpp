#include "series_api.hpp"

#include <algorithm>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "staracc/analysis/interval.hpp"
#include "staracc/mission/method_options.hpp"

namespace staracc::api {

using nlohmann::json;

namespace {

constexpr std::size_t kDefaultMaxPoints = 10000, kLargestMaxPoints = 100000;

double axis(const analysis::AxisSample& s, std::size_t a) {
  return a == 0 ? s.x : a == 1 ? s.y : s.z;
}

}  // namespace

std::vector<std::size_t> min_max_decimation(std::span<const analysis::AxisSample> samples,
                                            std::size_t max_points) {
  std::vector<std::size_t> keep;
  if (samples.size() <= max_points) {
    keep.resize(samples.size());
    for (std::size_t i = 0; i < keep.size(); ++i) keep[i] = i;
    return keep;
  }
  const std::size_t buckets = std::max<std::size_t>(1, max_points / 6);
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t first = b * samples.size() / buckets;
    const std::size_t end = (b + 1) * samples.size() / buckets;
    std::size_t extremes[6] = {first, first, first, first, first, first};
    for (std::size_t i = first; i < end; ++i) {
      for (std::size_t a = 0; a < 3; ++a) {
        const double v = axis(samples[i], a);
        if (v < axis(samples[extremes[2 * a]], a)) extremes[2 * a] = i;
        if (v > axis(samples[extremes[2 * a + 1]], a)) extremes[2 * a + 1] = i;
      }
    }
    std::sort(std::begin(extremes), std::end(extremes));
    for (const std::size_t i : extremes) {
      if (keep.empty() || keep.back() != i) keep.push_back(i);
    }
  }
  return keep;
}

Response orbit_series(std::uint32_t n, const Query& q, ServiceView& s) {
  if (auto bad = q.only({"kind", "max_points"})) throw *bad;
  const std::string kind = q.text("kind");
  if (kind != "relative") {
    throw BadParameter{"kind",
                       "give relative (METHODS section 7's residuals; the only kind so far)"};
  }
  const std::size_t max_points =
      q.whole_number("max_points", kDefaultMaxPoints, 6, kLargestMaxPoints);
  const auto orbit = from_store(s.store().orbits().find(n), "orbit");
  if (!orbit) return error(404, "not_found", "no orbit " + std::to_string(n));
  // The job's engine on the job's data, so the series is the one its figures came from.
  analysis::IntervalInput input =
      from_store(s.store().samples().load_interval(
                     orbit->start, orbit->end.value_or(std::numeric_limits<double>::infinity())),
                 "series");
  input.unit_a = s.mission().unit_a();
  input.unit_b = s.mission().unit_b();
  const analysis::IntervalResult result =
      analysis::analyze_interval(input, mission::method_options(s.mission()));
  const std::vector<analysis::AxisSample>& delta = result.relative.residuals;
  json time = json::array(), x = json::array(), y = json::array(), z = json::array();
  for (const std::size_t i : min_max_decimation(delta, max_points)) {
    time.push_back(delta[i].time);
    x.push_back(delta[i].x);
    y.push_back(delta[i].y);
    z.push_back(delta[i].z);
  }
  json body = {{"orbit", n},
               {"kind", kind},
               {"frame", input.unit_a},
               {"unit", "arcsec"},
               {"points", delta.size()},
               {"returned", time.size()},
               {"max_points", max_points},
               {"time_unix", std::move(time)},
               {"x", std::move(x)},
               {"y", std::move(y)},
               {"z", std::move(z)},
               {"reason",
                result.relative.outcome.ok ? json(nullptr) : json(result.relative.outcome.reason)}};
  return reply(200, body);
}

}  // namespace staracc::api
