// SPDX-License-Identifier: Apache-2.0
#include "trends_api.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "staracc/analysis/catalogue.hpp"
#include "staracc/report/json.hpp"

namespace staracc::api {

using nlohmann::json;

namespace {

// The figures a trend can follow: every figure of the catalogue.
std::string figure_names() {
  std::string names;
  for (const analysis::Figure& f : analysis::figures()) {
    if (!names.empty()) names += ", ";
    names += f.name;
  }
  return names;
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
  std::optional<double> value;         // unset where only the interval is a figure (a bound)
  std::optional<double> lower, upper;  // its 95 % interval, where the figure has one
};

// The figure of each orbit in [from, to) that has a result holding it, with its
// interval where it has one, or the interval alone where that is all the figure is
// (an upper bound), in time order (report's readers of stored results).
std::vector<Point> points_of(ServiceView& s, const analysis::Figure& figure,
                             const std::string& unit, const std::string& axis,
                             std::optional<double> from, std::optional<double> to) {
  std::vector<Point> out;
  std::optional<double> after;
  for (;;) {
    const auto page =
        from_store(read_store(s).orbits().page(from, to, after, 1000, false), "trends");
    for (const store::OrbitRecord& o : page) {
      const auto job = from_store(read_store(s).jobs().find(o.id), "trends");
      if (!job || job->result_json.empty()) continue;
      const json result = json::parse(job->result_json, nullptr, false);
      if (!result.is_object()) continue;
      Point p{o.number, o.start, report::figure_at(result, figure, unit, axis), std::nullopt,
              std::nullopt};
      if (const auto b = report::interval_at(result, figure, unit, axis)) {
        p.lower = b->lower;
        p.upper = b->upper;
      }
      if (p.value || p.upper) out.push_back(p);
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
    if (!p.value) continue;  // a bound is not a value to average
    const double start = std::floor(p.start / seconds) * seconds;
    if (out.empty() || out.back().start != start) out.push_back({start});
    Bucket& b = out.back();
    ++b.count;
    b.min = std::min(b.min, *p.value);
    b.max = std::max(b.max, *p.value);
    b.sum += *p.value;
  }
  return out;
}

// What a trends query asks for: the figure, and its unit and axis where it has them.
struct TrendQuery {
  const analysis::Figure* figure = nullptr;
  std::string unit, axis;
};

TrendQuery trend_query(const Query& q) {
  TrendQuery t;
  const std::string name = q.text("figure");
  t.figure = analysis::find_figure(name);
  if (t.figure == nullptr) throw BadParameter{"figure", "give " + figure_names()};
  const bool per_unit = t.figure->scope != analysis::FigureScope::kPair;
  const bool per_axis = t.figure->per_axis;
  t.unit = q.text("unit");
  t.axis = q.text("axis");
  if (per_unit && t.unit.empty()) throw BadParameter{"unit", name + " is per unit: give one"};
  if (!per_unit && !t.unit.empty()) throw BadParameter{"unit", name + " is not per unit"};
  if (per_axis && t.axis != "x" && t.axis != "y" && t.axis != "z")
    throw BadParameter{"axis", name + " is per axis: x, y or z"};
  if (!per_axis && !t.axis.empty()) throw BadParameter{"axis", name + " has no axes"};
  if (t.unit.find_first_of("/~") != std::string::npos)
    throw BadParameter{"unit", "not a unit name"};
  return t;
}

std::optional<double> limit_of(const TrendQuery& t, const ServiceView& s) {
  if (t.figure->rule.empty()) return std::nullopt;
  const alerts::AlertConfig rules = s.alert_rules();
  const alerts::Rule* r = rules.rule(std::string(t.figure->rule));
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
    const std::string name(t.figure->name);
    out = "orbit,start," + name + "," + name + "_lower," + name + "_upper\n";
    const auto bound = [](const std::optional<double>& v) { return v ? csv_number(*v) : ""; };
    for (const Point& p : points) {
      out += std::to_string(p.orbit) + "," + format_iso8601(p.start) + "," + bound(p.value) + "," +
             bound(p.lower) + "," + bound(p.upper) + "\n";
    }
  }
  const std::string what = std::string(t.figure->name) + (t.unit.empty() ? "" : "-" + t.unit) +
                           (t.axis.empty() ? "" : "-" + t.axis);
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
  json orbit = json::array(), start = json::array(), value = json::array(), lower = json::array(),
       upper = json::array();
  const auto bound = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
  for (const Point& p : points) {
    orbit.push_back(p.orbit);
    start.push_back(p.start);
    value.push_back(bound(p.value));
    lower.push_back(bound(p.lower));
    upper.push_back(bound(p.upper));
  }
  return {{"orbit", std::move(orbit)},
          {"start_unix", std::move(start)},
          {"value", std::move(value)},
          {"lower", std::move(lower)},
          {"upper", std::move(upper)}};
}

// A text of the catalogue, or null where it is "" (no gauge, no rule).
json text_or_null(std::string_view v) { return v.empty() ? json(nullptr) : json(v); }

json figure_json(const analysis::Figure& f, const alerts::AlertConfig& rules) {
  const alerts::Rule* rule = f.rule.empty() ? nullptr : rules.rule(std::string(f.rule));
  return {{"name", f.name},
          {"title", f.title},
          {"description", f.description},
          {"scope", analysis::scope_name(f.scope)},
          {"axes", f.per_axis ? json::array({"x", "y", "z"}) : json::array()},
          {"unit", f.unit},
          {"json_pointer", f.json_pointer},
          {"interval_pointer", text_or_null(f.interval_pointer)},
          {"metric", f.metric_family.empty()
                         ? json(nullptr)
                         : json{{"family", f.metric_family}, {"figure", f.metric_label}}},
          {"list_key", text_or_null(f.list_key)},
          {"rule", text_or_null(f.rule)},
          {"rule_enabled", rule != nullptr && rule->enabled},
          {"limit", figure_limit(rules, f)}};
}

}  // namespace

json rule_limit(const alerts::AlertConfig& rules, const std::string& rule, bool per_axis) {
  const alerts::Rule* r = rules.rule(rule);
  if (r == nullptr || !r->enabled) return nullptr;
  if (!per_axis) {
    const alerts::Threshold* t = r->threshold("");
    return t ? json(t->limit) : json(nullptr);
  }
  json out = json::object();
  for (const char* axis : {"x", "y", "z"}) {
    const alerts::Threshold* t = r->threshold(axis);
    out[axis] = t ? json(t->limit) : json(nullptr);
  }
  return out;
}

json figure_limit(const alerts::AlertConfig& rules, const analysis::Figure& f) {
  return f.rule.empty() ? json(nullptr) : rule_limit(rules, std::string(f.rule), f.per_axis);
}

Response list_figures(const Query& q, const ServiceView& s) {
  if (auto bad = q.only({})) throw *bad;
  const alerts::AlertConfig rules = s.alert_rules();
  json list = json::array();
  for (const analysis::Figure& f : analysis::figures()) list.push_back(figure_json(f, rules));
  return reply(200, {{"figures", std::move(list)}});
}

Response trends(const Query& q, ServiceView& s) {
  if (auto bad = q.only({"figure", "unit", "axis", "from", "to", "bucket", "format"})) throw *bad;
  const TrendQuery t = trend_query(q);
  const std::string format = q.text("format", "json");
  if (format != "json" && format != "csv") throw BadParameter{"format", "json or csv"};
  const double bucket = bucket_seconds(q);
  const std::vector<Point> points =
      points_of(s, *t.figure, t.unit, t.axis, q.time("from"), q.time("to"));
  if (format == "csv") return csv_reply(t, points, bucket);
  const std::optional<double> limit = limit_of(t, s);
  return reply(200, {{"figure", t.figure->name},
                     {"unit", t.unit.empty() ? json(nullptr) : json(t.unit)},
                     {"axis", t.axis.empty() ? json(nullptr) : json(t.axis)},
                     {"value_unit", t.figure->unit},
                     {"limit", limit ? json(*limit) : json(nullptr)},
                     {"bucket_s", bucket > 0 ? json(bucket) : json(nullptr)},
                     {bucket > 0 ? "buckets" : "orbits", columns_of(points, bucket)}});
}

}  // namespace staracc::api
