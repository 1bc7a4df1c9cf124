// SPDX-License-Identifier: Apache-2.0
#include "series_api.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "staracc/analysis/interval.hpp"
#include "staracc/jobs/orbit_jobs.hpp"
#include "staracc/mission/method_options.hpp"

namespace staracc::api {

using nlohmann::json;

namespace {

constexpr std::size_t kDefaultMaxPoints = 10000, kLargestMaxPoints = 100000;
constexpr double kMissing = std::numeric_limits<double>::quiet_NaN();
constexpr const char* kKinds = "attitude, nea, residuals, stars, temperatures, angle, relative";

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

// The series of a unit's kind: its samples of the orbit (the store loads only those,
// as for the job), prepared as the job prepares them (once per unit and request, in
// `prepared`).
SeriesColumns unit_series(const std::string& kind, const analysis::UnitInput& unit,
                          const analysis::MethodOptions& options,
                          std::map<std::string, analysis::PreparedSeries>& prepared) {
  if (kind == "stars" || kind == "temperatures") {
    return aux_of(unit.aux, kind == "temperatures");
  }
  if (kind == "attitude") return attitude_of(unit.attitude);
  const analysis::MethodOptions own = options.for_unit(unit.name);
  auto it = prepared.find(unit.name);
  if (it == prepared.end())
    it = prepared.emplace(unit.name, analysis::prepare_series(unit.attitude, own.series)).first;
  if (kind == "nea") return axes_of(analysis::nea_increments(it->second, own.nea));
  return axes_of(analysis::sliding_window_residuals(it->second, own.total));
}

json numbers(const std::vector<double>& v, const std::vector<std::size_t>& keep) {
  json out = json::array();
  for (const std::size_t i : keep) out.push_back(std::isfinite(v[i]) ? json(v[i]) : json(nullptr));
  return out;
}

}  // namespace

ArgumentOfLatitude::ArgumentOfLatitude(const std::vector<telemetry::DualSample>& dual,
                                       const analysis::AngleOptions& clock, double from)
    : period_s_(clock.orbit_period_s),
      node_unix_(clock.node_unix + period_s_ * std::floor((from - clock.node_unix) / period_s_)) {
  std::vector<std::pair<double, double>> samples;
  for (const telemetry::DualSample& d : dual) {
    if (std::isfinite(d.time) && std::isfinite(d.arg_lat_deg))
      samples.emplace_back(d.time, d.arg_lat_deg);
  }
  std::sort(samples.begin(), samples.end());
  for (const auto& [t, u] : samples) {
    if (!time_.empty() && t == time_.back()) continue;
    double unwrapped = u;
    if (!time_.empty()) {
      // The nominal rate says how many turns lie between two samples.
      const double expected = u_.back() + 360.0 * (t - time_.back()) / period_s_;
      unwrapped += 360.0 * std::round((expected - u) / 360.0);
    }
    time_.push_back(t);
    u_.push_back(unwrapped);
  }
}

double ArgumentOfLatitude::at(double t) const {
  if (time_.empty()) return 360.0 * (t - node_unix_) / period_s_;
  const auto hi = std::upper_bound(time_.begin(), time_.end(), t);
  if (hi == time_.begin()) return u_.front() - 360.0 * (time_.front() - t) / period_s_;
  if (hi == time_.end()) return u_.back() + 360.0 * (t - time_.back()) / period_s_;
  const auto i = static_cast<std::size_t>(hi - time_.begin());
  const double f = (t - time_[i - 1]) / (time_[i] - time_[i - 1]);
  return u_[i - 1] + f * (u_[i] - u_[i - 1]);
}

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

namespace {

std::vector<std::string> listed(const std::string& text) {
  std::vector<std::string> out;
  std::size_t from = 0;
  while (from <= text.size()) {
    const std::size_t comma = std::min(text.find(',', from), text.size());
    if (comma > from) out.push_back(text.substr(from, comma - from));
    from = comma + 1;
  }
  return out;
}

bool is_unit_kind(const std::string& kind) {
  return kind == "attitude" || kind == "nea" || kind == "residuals" || kind == "stars" ||
         kind == "temperatures";
}

SeriesColumns angle_of(const analysis::AnglePoints& p) {
  SeriesColumns s;
  s.time = p.time;
  s.columns = {{"raw", p.raw_arcsec}, {"aligned", p.aligned_arcsec}};
  return s;
}

std::string value_unit_of(const std::string& kind) {
  if (kind == "attitude") return "1";
  if (kind == "stars") return "stars (gray_dn: DN)";
  if (kind == "temperatures") return "degC";
  if (kind == "angle") return "arcsec from the nominal angle";
  return "arcsec";
}

// What one request asked for: its kinds, the units of the per-unit kinds, max_points.
struct SeriesRequest {
  std::vector<std::string> kinds, units;
  bool units_named = false, wants_pair = false;
  std::size_t max_points = kDefaultMaxPoints;
};

SeriesRequest series_request(const Query& q) {
  if (auto bad = q.only({"kind", "max_points", "unit"})) throw *bad;
  SeriesRequest r;
  r.kinds = listed(q.text("kind"));
  if (r.kinds.empty()) throw BadParameter{"kind", std::string("give one or more of ") + kKinds};
  bool wants_unit = false;
  for (const std::string& kind : r.kinds) {
    if (!is_unit_kind(kind) && kind != "relative" && kind != "angle")
      throw BadParameter{"kind", "'" + kind + "': give one or more of " + kKinds};
    if (std::count(r.kinds.begin(), r.kinds.end(), kind) > 1)
      throw BadParameter{"kind", "'" + kind + "' is named twice"};
    wants_unit = wants_unit || is_unit_kind(kind);
    r.wants_pair = r.wants_pair || !is_unit_kind(kind);
  }
  r.units = listed(q.text("unit"));
  r.units_named = !r.units.empty();
  if (r.units_named && !wants_unit)
    throw BadParameter{"unit", "relative and angle are of the pair: give no unit"};
  r.max_points = q.whole_number("max_points", kDefaultMaxPoints, 6, kLargestMaxPoints);
  return r;
}

json series_json(const std::string& kind, const json& tracker, const std::string& frame,
                 const SeriesColumns& series, const ArgumentOfLatitude& u, std::size_t max_points,
                 const json& reason) {
  const std::vector<std::size_t> keep = min_max_decimation(series, max_points);
  json arg_lat = json::array();
  for (const std::size_t i : keep) arg_lat.push_back(u.at(series.time[i]));
  json body = {{"kind", kind},
               {"tracker", tracker},
               {"frame", frame},
               {"unit", value_unit_of(kind)},
               {"points", series.time.size()},
               {"returned", keep.size()},
               {"time_unix", numbers(series.time, keep)},
               {"arg_lat_deg", std::move(arg_lat)},
               {"columns", json::array()},
               {"reason", reason}};
  for (const auto& [name, values] : series.columns) {
    body["columns"].push_back(name);
    body[name] = numbers(values, keep);
  }
  return body;
}

const analysis::UnitInput* unit_named(const analysis::IntervalInput& input,
                                      const std::string& name) {
  for (const analysis::UnitInput& u : input.units) {
    if (u.name == name) return &u;
  }
  return nullptr;
}

// The units a request's per-unit kinds are of: those named (each must have samples
// in the orbit), else every unit that has.
std::vector<const analysis::UnitInput*> units_of(const SeriesRequest& r,
                                                 const analysis::IntervalInput& input,
                                                 const store::OrbitRecord& orbit) {
  std::vector<const analysis::UnitInput*> out;
  if (!r.units_named) {
    for (const analysis::UnitInput& u : input.units) out.push_back(&u);
    std::sort(out.begin(), out.end(),
              [](const auto* a, const auto* b) { return a->name < b->name; });
    return out;
  }
  for (const std::string& name : r.units) {
    const analysis::UnitInput* u = unit_named(input, name);
    if (u == nullptr)
      throw BadParameter{
          "unit", "orbit " + std::to_string(orbit.number) + " has no samples of '" + name + "'"};
    if (std::find(out.begin(), out.end(), u) == out.end()) out.push_back(u);
  }
  return out;
}

}  // namespace

Response orbit_series(const store::OrbitRecord& orbit, const Query& q, ServiceView& s) {
  const SeriesRequest request = series_request(q);
  const double from = orbit.start;
  const double to = orbit.end.value_or(std::numeric_limits<double>::infinity());
  // The job's engine on the job's data, so a series is the one its figures came from;
  // the orbit is loaded once for every series asked for.
  analysis::IntervalInput input;
  from_store(jobs::load_stored_interval(read_store(s), s.mission(), from, to, input), "series");
  const analysis::MethodOptions options = mission::method_options(s.mission());
  const std::vector<const analysis::UnitInput*> units = units_of(request, input, orbit);
  const ArgumentOfLatitude arg_lat(input.dual, options.angle, from);
  std::map<std::string, analysis::PreparedSeries> prepared;
  std::optional<analysis::IntervalResult> pair;
  if (request.wants_pair) pair = analysis::analyze_interval(input, options);

  json out = json::array();
  for (const std::string& kind : request.kinds) {
    if (kind == "relative") {
      const json reason =
          pair->relative.outcome.ok ? json(nullptr) : json(pair->relative.outcome.reason);
      out.push_back(series_json(kind, nullptr, input.unit_a, axes_of(pair->relative.residuals),
                                arg_lat, request.max_points, reason));
    } else if (kind == "angle") {
      const json reason = pair->angle.outcome.ok ? json(nullptr) : json(pair->angle.outcome.reason);
      out.push_back(series_json(kind, nullptr, input.unit_a + "-" + input.unit_b,
                                angle_of(pair->angle.points), arg_lat, request.max_points, reason));
    } else {
      for (const analysis::UnitInput* u : units) {
        out.push_back(series_json(kind, u->name, u->name, unit_series(kind, *u, options, prepared),
                                  arg_lat, request.max_points, nullptr));
      }
    }
  }
  return reply(200, {{"orbit", orbit.number},
                     {"orbit_id", orbit.id},
                     {"max_points", request.max_points},
                     {"series", std::move(out)}});
}

}  // namespace staracc::api
