#include "series_api.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "staracc/analysis/interval.hpp"
#include "staracc/mission/method_options.hpp"

namespace staracc::api {

using nlohmann::json;

namespace {

constexpr std::size_t kDefaultMaxPoints = 10000, kLargestMaxPoints = 100000;
constexpr double kMissing = std::numeric_limits<double>::quiet_NaN();
constexpr const char* kKinds = "attitude, nea, residuals, stars, temperatures or relative";

SeriesColumns axes_of(const std::vector<analysis::AxisSample>& samples) {
  SeriesColumns s;
  s.columns = {{"x", {}}, {"y", {}}, {"z", {}}};
  for (const analysis::AxisSample& a : samples) {
    s.time.push_back(a.time);
    s.columns[0].second.push_back(a.x);
    s.columns[1].second.push_back(a.y);
    s.columns[2].second.push_back(a.z);
  }
  return s;
}

// The samples of [from, to), as the job takes them.
template <class Sample>
std::vector<Sample> within(const std::vector<Sample>& all, double from, double to) {
  std::vector<Sample> out;
  for (const Sample& s : all) {
    if (s.time >= from && s.time < to) out.push_back(s);
  }
  return out;
}

SeriesColumns attitude_of(const std::vector<telemetry::AttitudeSample>& samples) {
  SeriesColumns s;
  s.columns = {{"q0", {}}, {"q1", {}}, {"q2", {}}, {"q3", {}}, {"valid", {}}};
  for (const telemetry::AttitudeSample& a : samples) {
    s.time.push_back(a.time);
    const double values[] = {a.q.q0, a.q.q1, a.q.q2, a.q.q3, a.valid ? 1.0 : 0.0};
    for (std::size_t c = 0; c < 5; ++c) s.columns[c].second.push_back(values[c]);
  }
  return s;
}

SeriesColumns aux_of(const std::vector<telemetry::AuxSample>& samples, bool temperatures) {
  SeriesColumns s;
  if (temperatures) {
    s.columns = {{"mount_c", {}}, {"detector_c", {}}};
  } else {
    s.columns = {{"detected", {}}, {"guide", {}}, {"attitude", {}}, {"gray_dn", {}}};
  }
  for (const telemetry::AuxSample& a : samples) {
    s.time.push_back(a.time);
    if (temperatures) {
      s.columns[0].second.push_back(a.mount_temp_c.value_or(kMissing));
      s.columns[1].second.push_back(a.detector_temp_c.value_or(kMissing));
      continue;
    }
    const auto count = [&a](int telemetry::StarCounts::*m) {
      return a.stars ? static_cast<double>((*a.stars).*m) : kMissing;
    };
    s.columns[0].second.push_back(count(&telemetry::StarCounts::detected));
    s.columns[1].second.push_back(count(&telemetry::StarCounts::guide));
    s.columns[2].second.push_back(count(&telemetry::StarCounts::attitude));
    s.columns[3].second.push_back(a.gray_dn.value_or(kMissing));
  }
  return s;
}

// The series of a unit's kind: its samples, prepared as the job prepares them.
SeriesColumns unit_series(const std::string& kind, const analysis::UnitInput& unit, double from,
                          double to, const analysis::MethodOptions& options) {
  const auto attitude = within(unit.attitude, from, to);
  if (kind == "attitude") return attitude_of(attitude);
  if (kind == "stars" || kind == "temperatures") {
    return aux_of(within(unit.aux, from, to), kind == "temperatures");
  }
  const analysis::MethodOptions own = options.for_unit(unit.name);
  const analysis::PreparedSeries series = analysis::prepare_series(attitude, own.series);
  if (kind == "nea") return axes_of(analysis::nea_increments(series, own.nea));
  return axes_of(analysis::sliding_window_residuals(series, own.total));
}

json numbers(const std::vector<double>& v, const std::vector<std::size_t>& keep) {
  json out = json::array();
  for (const std::size_t i : keep) out.push_back(std::isfinite(v[i]) ? json(v[i]) : json(nullptr));
  return out;
}

}  // namespace

std::vector<std::size_t> min_max_decimation(const SeriesColumns& series, std::size_t max_points) {
  const std::size_t n = series.time.size();
  std::vector<std::size_t> keep;
  if (n <= max_points || series.columns.empty()) {
    keep.resize(n);
    for (std::size_t i = 0; i < n; ++i) keep[i] = i;
    return keep;
  }
  const std::size_t per_bucket = 2 * series.columns.size();
  const std::size_t buckets = std::max<std::size_t>(1, max_points / per_bucket);
  std::vector<std::size_t> extremes(per_bucket);
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t first = b * n / buckets, end = (b + 1) * n / buckets;
    std::fill(extremes.begin(), extremes.end(), first);
    for (std::size_t c = 0; c < series.columns.size(); ++c) {
      const std::vector<double>& v = series.columns[c].second;
      std::size_t& lo = extremes[2 * c];
      std::size_t& hi = extremes[2 * c + 1];
      for (std::size_t i = first; i < end; ++i) {
        // A missing value is never an extreme; a bucket that starts with one takes the
        // first value it has.
        if (std::isnan(v[i])) continue;
        if (std::isnan(v[lo]) || v[i] < v[lo]) lo = i;
        if (std::isnan(v[hi]) || v[i] > v[hi]) hi = i;
      }
    }
    std::vector<std::size_t> sorted = extremes;
    std::sort(sorted.begin(), sorted.end());
    for (const std::size_t i : sorted) {
      if (keep.empty() || keep.back() != i) keep.push_back(i);
    }
  }
  return keep;
}

Response orbit_series(std::uint32_t n, const Query& q, ServiceView& s) {
  if (auto bad = q.only({"kind", "max_points", "unit"})) throw *bad;
  const std::string kind = q.text("kind");
  const bool of_unit = kind == "attitude" || kind == "nea" || kind == "residuals" ||
                       kind == "stars" || kind == "temperatures";
  if (!of_unit && kind != "relative") throw BadParameter{"kind", std::string("give ") + kKinds};
  const std::size_t max_points =
      q.whole_number("max_points", kDefaultMaxPoints, 6, kLargestMaxPoints);
  const std::string unit = q.text("unit");
  if (of_unit && unit.empty()) throw BadParameter{"unit", "give the unit of kind " + kind};
  if (!of_unit && !unit.empty()) throw BadParameter{"unit", "relative is of the pair: give none"};
  const auto orbit = from_store(s.store().orbits().find(n), "orbit");
  if (!orbit) return error(404, "not_found", "no orbit " + std::to_string(n));
  const double from = orbit->start;
  const double to = orbit->end.value_or(std::numeric_limits<double>::infinity());
  // The job's engine on the job's data, so a series is the one its figures came from.
  analysis::IntervalInput input = from_store(s.store().samples().load_interval(from, to), "series");
  input.unit_a = s.mission().unit_a();
  input.unit_b = s.mission().unit_b();
  const analysis::MethodOptions options = mission::method_options(s.mission());
  SeriesColumns series;
  std::string frame = input.unit_a, value_unit = "arcsec";
  json reason = nullptr;
  if (of_unit) {
    const auto it = std::find_if(input.units.begin(), input.units.end(),
                                 [&unit](const analysis::UnitInput& u) { return u.name == unit; });
    if (it == input.units.end()) {
      throw BadParameter{"unit",
                         "orbit " + std::to_string(n) + " has no samples of '" + unit + "'"};
    }
    series = unit_series(kind, *it, from, to, options);
    frame = unit;
    value_unit = kind == "attitude"       ? "1"
                 : kind == "stars"        ? "stars (gray_dn: DN)"
                 : kind == "temperatures" ? "degC"
                                          : "arcsec";
  } else {
    const analysis::IntervalResult result = analysis::analyze_interval(input, options);
    series = axes_of(result.relative.residuals);
    if (!result.relative.outcome.ok) reason = result.relative.outcome.reason;
  }
  const std::vector<std::size_t> keep = min_max_decimation(series, max_points);
  json body = {{"orbit", n},
               {"kind", kind},
               {"frame", frame},
               {"unit", value_unit},
               {"points", series.time.size()},
               {"returned", keep.size()},
               {"max_points", max_points},
               {"time_unix", numbers(series.time, keep)},
               {"columns", json::array()},
               {"reason", reason}};
  for (const auto& [name, values] : series.columns) {
    body["columns"].push_back(name);
    body[name] = numbers(values, keep);
  }
  return reply(200, body);
}

}  // namespace staracc::api
