// SPDX-License-Identifier: Apache-2.0
#include "trends_api.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace staracc::api {

using nlohmann::json;

namespace {

// A figure of the stored result: where it is, whether it is per unit and per axis,
// and the alert rule whose limit it is held to (none for some).
struct TrendFigure {
  const char* name;
  const char* path;  // a JSON pointer with {unit} and {axis} in it
  const char* rule;  // "" when no rule holds it
};

constexpr TrendFigure kFigures[] = {
    {"nea", "/units/{unit}/nea/{axis}", "nea"},
    {"nea_white", "/units/{unit}/nea_white/{axis}", "nea_white"},
    {"nea_detrended", "/units/{unit}/nea_detrended/{axis}", "nea_detrended"},
    {"total", "/units/{unit}/total/{axis}", "total"},
    {"lsfe", "/units/{unit}/lsfe/{axis}", "lsfe"},
    {"full_band", "/relative/per_unit/{unit}/{axis}", "full_band"},
    {"relative", "/relative/three_sigma/{axis}", ""},
    {"angle_aligned", "/angle/aligned/angle_3sigma", "angle_3sigma"},
    {"angle_raw", "/angle/angle_3sigma", ""},
};

std::string figure_names() {
  std::string names;
  for (const TrendFigure& f : kFigures) {
    if (!names.empty()) names += ", ";
    names += f.name;
  }
  return names;
}

void replace(std::string& s, const std::string& what, const std::string& with) {
  if (const auto at = s.find(what); at != std::string::npos) s.replace(at, what.size(), with);
}

// "hour", "day", "week", or whole seconds from 60; 0 when not given (per orbit).
double bucket_seconds(const Query& q) {
  if (!q.has("bucket")) return 0;
  const std::string b = q.text("bucket");
  if (b == "hour") return 3600;
  if (b == "day") return 86400;
  if (b == "week") return 7 * 86400.0;
  return static_cast<double>(q.whole_number("bucket", 0, 60, std::size_t{366} * 86400));
}

struct Point {
  std::uint32_t orbit;
  double start;
  double value;
};

// The figure of each orbit in [from, to) that has a result holding it, in time order.
std::vector<Point> points_of(ServiceView& s, const json::json_pointer& where,
                             std::optional<double> from, std::optional<double> to) {
  std::vector<Point> out;
  std::optional<double> after;
  for (;;) {
    const auto page = from_store(s.store().orbits().page(from, to, after, 1000, false), "trends");
    for (const store::OrbitRecord& o : page) {
      const auto job = from_store(s.store().jobs().find(o.id), "trends");
      if (!job || job->result_json.empty()) continue;
      const json result = json::parse(job->result_json, nullptr, false);
      if (!result.is_object() || !result.contains(where)) continue;
      const json& v = result.at(where);
      if (v.is_number()) out.push_back({o.number, o.start, v.get<double>()});
    }
    if (page.size() < 1000) return out;
    after = page.back().start;
  }
}

struct Bucket {
  double start = 0;
  std::size_t count = 0;
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  double sum = 0;
};

// Buckets of `seconds` from the unix epoch (a day bucket is a UTC day), those with points.
std::vector<Bucket> buckets_of(const std::vector<Point>& points, double seconds) {
  std::vector<Bucket> out;
  for (const Point& p : points) {
    const double start = std::floor(p.start / seconds) * seconds;
    if (out.empty() || out.back().start != start) out.push_back({start});
    Bucket& b = out.back();
    ++b.count;
    b.min = std::min(b.min, p.value);
    b.max = std::max(b.max, p.value);
    b.sum += p.value;
  }
  return out;
}

// What a trends query asks for: the figure, where it is in a result, and its limit.
struct TrendQuery {
  const TrendFigure* figure = nullptr;
  std::string unit, axis, path;
};

TrendQuery trend_query(const Query& q) {
  TrendQuery t;
  const std::string name = q.text("figure");
  const auto* figure = std::find_if(std::begin(kFigures), std::end(kFigures),
                                    [&name](const TrendFigure& f) { return name == f.name; });
  if (figure == std::end(kFigures)) throw BadParameter{"figure", "give " + figure_names()};
  t.figure = figure;
  t.path = figure->path;
  const bool per_unit = t.path.find("{unit}") != std::string::npos;
  const bool per_axis = t.path.find("{axis}") != std::string::npos;
  t.unit = q.text("unit");
  t.axis = q.text("axis");
  if (per_unit && t.unit.empty()) throw BadParameter{"unit", name + " is per unit: give one"};
  if (!per_unit && !t.unit.empty()) throw BadParameter{"unit", name + " is not per unit"};
  if (per_axis && t.axis != "x" && t.axis != "y" && t.axis != "z")
    throw BadParameter{"axis", name + " is per axis: x, y or z"};
  if (!per_axis && !t.axis.empty()) throw BadParameter{"axis", name + " has no axes"};
  if (t.unit.find_first_of("/~") != std::string::npos)
    throw BadParameter{"unit", "not a unit name"};
  replace(t.path, "{unit}", t.unit);
  replace(t.path, "{axis}", t.axis);
  return t;
}

std::optional<double> limit_of(const TrendQuery& t, const ServiceView& s) {
  if (*t.figure->rule == '\0') return std::nullopt;
  const alerts::AlertConfig rules = s.alert_rules();
  const alerts::Rule* r = rules.rule(t.figure->rule);
  if (!r || !r->enabled) return std::nullopt;
  const alerts::Threshold* threshold = r->threshold(t.axis);
  return threshold ? std::optional<double>(threshold->limit) : std::nullopt;
}

Response csv_reply(const TrendQuery& t, const std::vector<Point>& points, double bucket) {
  std::string out;
  if (bucket > 0) {
    out = "bucket_start,count,min,max,mean\n";
    for (const Bucket& b : buckets_of(points, bucket)) {
      out += format_iso8601(b.start) + "," + std::to_string(b.count) + "," + csv_number(b.min) +
             "," + csv_number(b.max) + "," + csv_number(b.sum / static_cast<double>(b.count)) +
             "\n";
    }
  } else {
    out = std::string("orbit,start,") + t.figure->name + "\n";
    for (const Point& p : points) {
      out += std::to_string(p.orbit) + "," + format_iso8601(p.start) + "," + csv_number(p.value) +
             "\n";
    }
  }
  const std::string what =
      t.figure->name + (t.unit.empty() ? "" : "-" + t.unit) + (t.axis.empty() ? "" : "-" + t.axis);
  return csv_attachment(std::move(out), "trend-" + what);
}

json columns_of(const std::vector<Point>& points, double bucket) {
  if (bucket > 0) {
    json start = json::array(), count = json::array(), lo = json::array(), hi = json::array(),
         mean = json::array();
    for (const Bucket& b : buckets_of(points, bucket)) {
      start.push_back(b.start);
      count.push_back(b.count);
      lo.push_back(b.min);
      hi.push_back(b.max);
      mean.push_back(b.sum / static_cast<double>(b.count));
    }
    return {{"start_unix", std::move(start)},
            {"count", std::move(count)},
            {"min", std::move(lo)},
            {"max", std::move(hi)},
            {"mean", std::move(mean)}};
  }
  json orbit = json::array(), start = json::array(), value = json::array();
  for (const Point& p : points) {
    orbit.push_back(p.orbit);
    start.push_back(p.start);
    value.push_back(p.value);
  }
  return {
      {"orbit", std::move(orbit)}, {"start_unix", std::move(start)}, {"value", std::move(value)}};
}

}  // namespace

Response trends(const Query& q, ServiceView& s) {
  if (auto bad = q.only({"figure", "unit", "axis", "from", "to", "bucket", "format"})) throw *bad;
  const TrendQuery t = trend_query(q);
  const std::string format = q.text("format", "json");
  if (format != "json" && format != "csv") throw BadParameter{"format", "json or csv"};
  const double bucket = bucket_seconds(q);
  const std::vector<Point> points =
      points_of(s, json::json_pointer(t.path), q.time("from"), q.time("to"));
  if (format == "csv") return csv_reply(t, points, bucket);
  const std::optional<double> limit = limit_of(t, s);
  return reply(200, {{"figure", t.figure->name},
                     {"unit", t.unit.empty() ? json(nullptr) : json(t.unit)},
                     {"axis", t.axis.empty() ? json(nullptr) : json(t.axis)},
                     {"value_unit", "arcsec"},
                     {"limit", limit ? json(*limit) : json(nullptr)},
                     {"bucket_s", bucket > 0 ? json(bucket) : json(nullptr)},
                     {bucket > 0 ? "buckets" : "orbits", columns_of(points, bucket)}});
}

}  // namespace staracc::api
