// SPDX-License-Identifier: Apache-2.0
#include "staracc/api/handler.hpp"

#include <algorithm>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <stdexcept>

#include "alerts_api.hpp"
#include "console.hpp"
#include "mission_view.hpp"
#include "orbit_ref.hpp"
#include "query.hpp"
#include "series_api.hpp"
#include "staracc/analysis/catalogue.hpp"
#include "staracc/analysis/interval.hpp"
#include "staracc/core/text.hpp"
#include "staracc/core/time.hpp"
#include "staracc/jobs/orbit_jobs.hpp"
#include "staracc/link/counters_json.hpp"
#include "staracc/mission/method_options.hpp"
#include "staracc/report/json.hpp"
#include "trends_api.hpp"

namespace staracc::api {
namespace {

using nlohmann::json;

// The path's segments, percent-decoded; nothing when one is not UTF-8.
std::optional<std::vector<std::string>> split_path(std::string_view path) {
  std::vector<std::string> parts;
  while (!path.empty()) {
    if (path.front() == '/') {
      path.remove_prefix(1);
      continue;
    }
    const auto slash = path.find('/');
    parts.emplace_back(percent_decode(path.substr(0, slash)));
    if (!is_valid_utf8(parts.back())) return std::nullopt;
    if (slash == std::string_view::npos) break;
    path.remove_prefix(slash);
  }
  return parts;
}

json job_json(const store::JobRecord& j) {
  json o = {
      {"state", store::job_state_name(j.state)}, {"runs", j.runs}, {"queued_at", j.queued_at}};
  if (!j.started_at.empty()) o["started_at"] = j.started_at;
  if (!j.finished_at.empty()) o["finished_at"] = j.finished_at;
  if (j.duration_s) o["duration_s"] = *j.duration_s;
  if (!j.reason.empty()) o["reason"] = j.reason;
  return o;
}

// The figures an orbit list shows, in JSON and in CSV (the catalogue's with a list
// key), each with the limit of its rule in use: made once per request.
struct ListedFigures {
  struct Entry {
    const analysis::Figure* figure;
    json limit;
  };
  std::vector<Entry> of_units, of_pair;  // per unit and axis; the pair's, one value each

  explicit ListedFigures(const alerts::AlertConfig& rules) {
    for (const analysis::Figure& f : analysis::figures()) {
      if (f.list_key.empty()) continue;
      (f.scope == analysis::FigureScope::kPair ? of_pair : of_units)
          .push_back({&f, figure_limit(rules, f)});
    }
  }
};

// A figure of a stored result; null where there is none.
json value_at(const json& result, const analysis::Figure& figure, const std::string& unit = "",
              const std::string& axis = "") {
  const auto v = report::figure_at(result, figure, unit, axis);
  return v ? json(*v) : json(nullptr);
}

// A figure's 95 % interval in a stored result, {lower, upper}; null where it has none.
json interval_of(const json& result, const analysis::Figure& figure, const std::string& unit = "",
                 const std::string& axis = "") {
  const auto b = report::interval_at(result, figure, unit, axis);
  return b ? json{{"lower", b->lower}, {"upper", b->upper}} : json(nullptr);
}

// The figures an orbit list shows, each with its unit of measure, its limit and its
// 95 % interval: per unit and axis (an axis with neither left out), and the pair's as
// one value.
json headline(const json& result, const ListedFigures& listed) {
  json h = json::object();
  if (!result.is_object()) return h;
  const json units = result.value("units", json::object());  // kept alive for the loop
  for (const auto& [unit, u] : units.items()) {
    for (const auto& [figure, limit] : listed.of_units) {
      json f = json::object();
      json intervals = json::object();
      for (const char* axis : {"x", "y", "z"}) {
        // An axis with neither a value nor an interval is left out; one with only an
        // interval is a bound (lsfe_corrected's upper bound): null, with its interval.
        const json v = value_at(result, *figure, unit, axis);
        json i = interval_of(result, *figure, unit, axis);
        if (v.is_null() && i.is_null()) continue;
        f[axis] = v;
        if (!i.is_null()) intervals[axis] = std::move(i);
      }
      f["unit"] = figure->unit;
      f["limit"] = limit;
      if (!intervals.empty()) f["interval"] = std::move(intervals);
      h[unit][std::string(figure->list_key)] = std::move(f);
    }
  }
  for (const auto& [figure, limit] : listed.of_pair) {
    // A result made without the figure's method has no entry for it.
    if (!result.contains(analysis::figure_section(*figure))) continue;
    json f = {{"value", value_at(result, *figure)}, {"unit", figure->unit}, {"limit", limit}};
    if (json i = interval_of(result, *figure); !i.is_null()) f["interval"] = std::move(i);
    h[std::string(figure->list_key)] = std::move(f);
  }
  return h;
}

// What a request needs (RFC 6750 §3): no tokens configured makes every write a 403
// (the API is read-only); a missing or unknown token a 401; a token whose role is
// below the endpoint's a 403. Each with its WWW-Authenticate.
std::optional<Response> refuse(const Request& r, const ApiOptions& o, std::optional<Role> needs,
                               std::optional<ApiToken>& who) {
  who = authenticate(o.access, r.authorization);
  if (!needs) return std::nullopt;
  const char* realm = "Bearer realm=\"staracc\"";
  if (o.access.tokens.empty()) {
    Response res =
        error(403, "read_only", "the API is read-only: the daemon's config names no tokens_file");
    res.headers.emplace_back("WWW-Authenticate", realm);
    return res;
  }
  if (!who) {
    Response res = error(401, "unauthorized",
                         std::string("this needs 'Authorization: Bearer <token>' of role ") +
                             role_name(*needs) + " or above");
    res.headers.emplace_back(
        "WWW-Authenticate",
        std::string(realm) + (r.authorization.empty() ? "" : ", error=\"invalid_token\""));
    return res;
  }
  if (who->role < *needs) {
    Response res = error(403, "forbidden",
                         "token '" + who->name + "' has role " + role_name(who->role) +
                             "; this needs " + role_name(*needs));
    res.headers.emplace_back("WWW-Authenticate",
                             std::string(realm) + ", error=\"insufficient_scope\"");
    return res;
  }
  return std::nullopt;
}

// The orbit list as CSV for a spreadsheet or a report: one row per orbit, its times in
// ISO 8601, then each headline figure per unit and axis, each followed by its 95 %
// interval's bounds (NAME_lower, NAME_upper; empty for a figure without one); the next
// page in a Link header.
Response orbits_csv(const json& list, const std::string& next, const Query& q,
                    const mission::MissionDictionary& mission, const ListedFigures& listed) {
  std::string out = "orbit,id,start,end,closed,job";
  std::string no_figures;  // a gap row's empty figure cells
  for (const mission::UnitInfo& u : mission.units) {
    for (const auto& [f, limit] : listed.of_units) {
      for (const char* a : {"x", "y", "z"}) {
        const std::string name = u.name + "_" + std::string(f->list_key) + "_" + a;
        out += "," + name + "," + name + "_lower," + name + "_upper";
        no_figures += ",,,";
      }
    }
  }
  for (const auto& [f, limit] : listed.of_pair) {
    const std::string name(f->list_key);
    out += "," + name + "," + name + "_lower," + name + "_upper";
    no_figures += ",,,";
  }
  out += "\n";
  auto cell = [](const json& v) {
    return v.is_number() ? "," + csv_number(v.get<double>()) : std::string(",");
  };
  // A figure's cell and its interval's two.
  auto cells = [&cell](const json& v, const json& interval) {
    const bool has = interval.is_object();
    return cell(v) + cell(has ? interval.value("lower", json()) : json()) +
           cell(has ? interval.value("upper", json()) : json());
  };
  for (const json& o : list) {
    if (o.contains("gap")) {  // orbits missing: their span, the row's figures empty
      const json& g = o["gap"];
      out += ",," + g["from"].get<std::string>() + "," + g["to"].get<std::string>() +
             ",0,missing " + std::to_string(g["missing_orbits"].get<long long>()) + no_figures +
             "\n";
      continue;
    }
    const json h = o.value("headline", json::object());
    const json none = json::object();
    out += std::to_string(o["number"].get<std::uint32_t>()) + "," +
           std::to_string(o["id"].get<std::uint32_t>()) + "," + o["start"].get<std::string>() +
           "," + (o["end"].is_string() ? o["end"].get<std::string>() : "") + "," +
           (o["closed"].get<bool>() ? "1" : "0") + "," +
           (o["job"].is_object() ? o["job"]["state"].get<std::string>() : "");
    for (const mission::UnitInfo& u : mission.units) {
      const json& unit = h.is_object() && h.contains(u.name) ? h[u.name] : none;
      for (const auto& [f, limit] : listed.of_units) {
        const std::string key(f->list_key);
        const json figure = unit.value(key, none);
        const json intervals = figure.value("interval", none);
        for (const char* a : {"x", "y", "z"})
          out += cells(figure.value(a, json()), intervals.value(a, json()));
      }
    }
    for (const auto& [f, limit] : listed.of_pair) {
      const json v = h.is_object() ? h.value(std::string(f->list_key), json::object()) : json();
      out += v.is_object() ? cells(v.value("value", json()), v.value("interval", json()))
                           : cells(json(), json());
    }
    out += "\n";
  }
  Response res = csv_attachment(std::move(out), "orbits");
  // The same query from the next page on.
  if (!next.empty())
    link_next_csv_page(res, "/api/v1/orbits", {"from", "to", "limit", "order"}, q, next);
  return res;
}

// A row for the orbits missing between two listed ones (in either order), when the
// time between their starts holds at least one more nominal period: what was not
// received is shown, not left out.
std::optional<json> gap_between(const store::OrbitRecord& a, const store::OrbitRecord& b,
                                double period_s) {
  const store::OrbitRecord& early = a.start < b.start ? a : b;
  const store::OrbitRecord& late = a.start < b.start ? b : a;
  const long long missing = std::llround((late.start - early.start) / period_s) - 1;
  if (missing < 1) return std::nullopt;
  const double from = early.end.value_or(early.start + period_s);
  return json{{"gap",
               {{"from", format_iso8601(from)},
                {"to", format_iso8601(late.start)},
                {"missing_orbits", missing},
                {"after_id", early.id},
                {"before_id", late.id}}}};
}

Response list_orbits(const Query& q, ServiceView& s, const ApiOptions& o) {
  if (auto bad = q.only({"from", "to", "limit", "cursor", "order", "format"})) throw *bad;
  const std::string format = q.text("format", "json");
  if (format != "json" && format != "csv") throw BadParameter{"format", "json or csv"};
  const auto from = q.time("from"), to = q.time("to");
  const std::string order = q.has("order") ? q.text("order") : "asc";
  if (order != "asc" && order != "desc") {
    throw BadParameter{"order", "asc (oldest first, the default) or desc (newest first)"};
  }
  const std::size_t limit = q.limit(o);
  // The cursor is the last orbit's start, in full (orbits are listed in time order).
  std::optional<double> after;
  if (q.has("cursor")) {
    const std::string c = q.text("cursor");
    double v = 0;
    const auto [p, ec] = std::from_chars(c.data(), c.data() + c.size(), v);
    if (c.empty() || ec != std::errc{} || p != c.data() + c.size() || !std::isfinite(v))
      throw BadParameter{"cursor", "not a cursor this API gave"};
    after = v;
  }
  const auto orbits = from_store(
      read_store(s).orbits().page(from, to, after, limit + 1, order == "desc"), "orbits");
  const ListedFigures listed(s.alert_rules());
  json list = json::array();
  const double period = s.mission().constants.orbit_period_s;
  // A page after the first opens with the gap before its first orbit, if any: the
  // orbit the previous page ended with is the cursor's.
  if (after && !orbits.empty()) {
    const auto before = from_store(
        read_store(s).orbits().page(from, to, orbits.front().start, 1, order != "desc"), "orbits");
    if (!before.empty()) {
      if (auto gap = gap_between(before.front(), orbits.front(), period)) list.push_back(*gap);
    }
  }
  for (std::size_t i = 0; i < orbits.size() && i < limit; ++i) {
    if (i > 0) {
      if (auto gap = gap_between(orbits[i - 1], orbits[i], period)) list.push_back(*gap);
    }
    json item = orbit_json(orbits[i]);
    const auto job = from_store(read_store(s).jobs().find(orbits[i].id), "job");
    item["job"] = job ? job_json(*job) : json(nullptr);
    const json result =
        job && !job->result_json.empty() ? json::parse(job->result_json, nullptr, false) : json();
    item["headline"] = result.is_object() ? headline(result, listed) : json(nullptr);
    // Whether the figures are of the whole orbit, and if not why (docs/methods.md,
    // "Coverage"); null before the orbit has a result.
    const json* coverage = result.is_object() ? report::find_path(result, {"coverage"}) : nullptr;
    item["coverage"] = coverage ? json{{"complete", coverage->value("complete", false)},
                                       {"shortfalls", coverage->value("shortfalls", json::array())}}
                                : json(nullptr);
    list.push_back(std::move(item));
  }
  const std::string next =
      orbits.size() > limit ? csv_number(orbits[limit - 1].start) : std::string();
  if (format == "csv") return orbits_csv(list, next, q, s.mission(), listed);
  json body = {{"orbits", list}, {"next_cursor", next.empty() ? json(nullptr) : json(next)}};
  return reply(200, body);
}

// The limits of every figure of a result with an alert rule, by the rule's name (the
// per-unit figures' limits are the same for each unit), all in arcseconds.
json figure_limits(const alerts::AlertConfig& rules) {
  json out = {{"unit", "arcsec"}};
  for (const alerts::Rule& r : rules.rules) {
    if (r.value_unit != "arcsec") continue;
    out[r.name] = rule_limit(rules, r.name, r.threshold("") == nullptr);
  }
  return out;
}

Response get_orbit(const store::OrbitRecord& orbit, ServiceView& s) {
  const auto job = from_store(read_store(s).jobs().find(orbit.id), "job");
  // The stored job output goes out as it is: never recomputed, never re-parsed.
  const bool has_result = job && !job->result_json.empty();
  std::string body =
      "{\"orbit\":" +
      orbit_json(orbit).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) +
      ",\"job\":" +
      (job ? job_json(*job).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)
           : std::string("null")) +
      ",\"result\":" + (has_result ? job->result_json : std::string("null")) +
      ",\"limits\":" + figure_limits(s.alert_rules()).dump() + "}";
  return {200, "application/json", std::move(body)};
}

// The newest orbit whose job is done: what an operator looks at first.
Response latest_orbit(ServiceView& s) {
  const auto latest = from_store(read_store(s).jobs().latest_done(1), "latest orbit");
  if (latest.empty()) return error(404, "not_found", "no orbit has a result yet");
  const auto orbit =
      from_store(read_store(s).orbits().find(latest.front().orbit_id), "latest orbit");
  if (!orbit) return error(404, "not_found", "no orbit has a result yet");
  return get_orbit(*orbit, s);
}

Response reprocess(const store::OrbitRecord& orbit, ServiceView& s) {
  const auto queued = from_store(write_store(s).jobs().queue(orbit.id), "reprocess");
  if (!queued) return error(404, "not_found", "no orbit " + orbit_ref(orbit));
  return reply(202, {{"orbit", orbit.number}, {"orbit_id", orbit.id}, {"job", "queued"}});
}

Response analyse(const Request& r, ServiceView& s, const ApiOptions& o) {
  const json body = json::parse(r.body, nullptr, false);
  if (body.is_discarded() || !body.is_object())
    return error(400, "bad_body", "the body must be a JSON object {\"from\", \"to\"}");
  for (const auto& [k, v] : body.items()) {
    if (k != "from" && k != "to") return error(400, "bad_body", "unknown field '" + k + "'");
  }
  double t[2] = {0, 0};
  const char* names[2] = {"from", "to"};
  // The time forms of the query strings: ISO 8601 UTC or unix seconds, the latter as a
  // JSON number or as text.
  for (int i = 0; i < 2; ++i) {
    const auto v = body.find(names[i]);
    if (v != body.end() && v->is_number() && std::isfinite(v->get<double>())) {
      t[i] = v->get<double>();
      continue;
    }
    if (v == body.end() || !v->is_string()) {
      return error(400, "bad_body",
                   std::string("'") + names[i] + "' must be an ISO 8601 UTC time or unix seconds");
    }
    auto p = parse_time(v->get<std::string>());
    if (!p) return error(400, "bad_body", std::string("'") + names[i] + "': " + p.error());
    t[i] = p.value();
  }
  if (t[1] <= t[0]) return error(400, "bad_body", "'to' must be after 'from'");
  if (t[1] - t[0] > o.max_analysis_span_s) {
    return error(400, "bad_body",
                 "the interval is longer than " +
                     std::to_string(static_cast<long>(o.max_analysis_span_s)) + " s");
  }
  const auto result =
      from_store(jobs::analyse_stored(read_store(s), s.mission(), t[0], t[1]), "analysis");
  return reply(200, report::interval_json(result));
}

// Each attitude sample's auxiliary sample (star counts, temperatures, gray value): the
// unit's nearest in time within half its nominal period, else none. Aux packets are
// stamped with the read time, attitude with the exposure mid-time (ICD §4.1, §4.4).
std::vector<const telemetry::AuxSample*> aux_of_rows(
    const std::vector<telemetry::AttitudeSample>& rows, std::size_t n, const std::string& unit,
    ServiceView& s) {
  std::vector<const telemetry::AuxSample*> out(n, nullptr);
  if (n == 0) return out;
  const double half =
      mission::method_options(s.mission()).for_unit(unit).series.nominal_period_s / 2;
  thread_local analysis::IntervalInput loaded;  // reused: a page's aux, no new memory
  from_store(read_store(s).samples().load_interval(rows.front().time - half,
                                                   rows[n - 1].time + half, loaded),
             "samples");
  const analysis::UnitInput* u = nullptr;
  for (const analysis::UnitInput& each : loaded.units) {
    if (each.name == unit) u = &each;
  }
  if (u == nullptr || u->aux.empty()) return out;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = rows[i].time;
    auto it = std::lower_bound(u->aux.begin(), u->aux.end(), t,
                               [](const telemetry::AuxSample& a, double v) { return a.time < v; });
    const telemetry::AuxSample* best = nullptr;
    for (auto c : {it, it == u->aux.begin() ? it : it - 1}) {
      if (c == u->aux.end() || std::abs(c->time - t) > half) continue;
      if (best == nullptr || std::abs(c->time - t) < std::abs(best->time - t)) best = &*c;
    }
    out[i] = best;
  }
  return out;
}

// A page of samples as CSV, in the columns `staracc analyze --csv` reads (an empty cell
// where the telemetry had no value); the next page in a Link header.
Response samples_csv(const std::string& unit, const std::vector<telemetry::AttitudeSample>& rows,
                     const std::vector<const telemetry::AuxSample*>& aux, const char* cursor,
                     const Query& q) {
  std::string out =
      "unit,time,q0,q1,q2,q3,valid,mode,detected,guide,attitude_stars,mount_temp_c,"
      "detector_temp_c,gray_dn\n";
  char line[320];
  auto number = [](const std::optional<double>& v) { return v ? csv_number(*v) : std::string(); };
  for (std::size_t i = 0; i < aux.size(); ++i) {
    const auto& a = rows[i];
    std::snprintf(line, sizeof line, "%s,%.17g,%.17g,%.17g,%.17g,%.17g,%d,%d,", unit.c_str(),
                  a.time, a.q.q0, a.q.q1, a.q.q2, a.q.q3, a.valid ? 1 : 0,
                  static_cast<int>(a.mode));
    out += line;
    const telemetry::AuxSample* x = aux[i];
    if (x != nullptr && x->stars) {
      out += std::to_string(x->stars->detected) + "," + std::to_string(x->stars->guide) + "," +
             std::to_string(x->stars->attitude) + ",";
    } else {
      out += ",,,";
    }
    out += x ? number(x->mount_temp_c) + "," + number(x->detector_temp_c) + "," +
                   number(x->gray_dn) + "\n"
             : ",,\n";
  }
  Response res = csv_attachment(std::move(out), "samples-" + unit);
  if (*cursor != '\0') {
    link_next_csv_page(res, "/api/v1/units/" + percent_encode(unit) + "/samples",
                       {"from", "to", "limit"}, q, cursor);
  }
  return res;
}

json aux_json(const telemetry::AuxSample* x) {
  if (x == nullptr) return nullptr;
  auto v = [](const std::optional<double>& d) { return d ? json(*d) : json(nullptr); };
  return {{"stars", x->stars ? json{{"detected", x->stars->detected},
                                    {"guide", x->stars->guide},
                                    {"attitude", x->stars->attitude}}
                             : json(nullptr)},
          {"mount_temp_c", v(x->mount_temp_c)},
          {"detector_temp_c", v(x->detector_temp_c)},
          {"gray_dn", v(x->gray_dn)}};
}

Response samples(const std::string& unit, const Query& q, ServiceView& s, const ApiOptions& o) {
  if (auto bad = q.only({"from", "to", "limit", "cursor", "format"})) throw *bad;
  const std::string format = q.text("format", "json");
  if (format != "json" && format != "csv") throw BadParameter{"format", "json or csv"};
  bool known = false;
  for (const auto& [name, n] : from_store(read_store(s).samples().units(), "units"))
    known = known || name == unit;
  if (!known) return error(404, "not_found", "no unit " + unit);
  std::optional<double> after;
  if (q.has("cursor")) {
    double v = 0;
    const std::string c = q.text("cursor");
    const auto [p, ec] = std::from_chars(c.data(), c.data() + c.size(), v);
    if (ec != std::errc{} || p != c.data() + c.size())
      throw BadParameter{"cursor", "not a cursor this API gave"};
    after = v;
  }
  const std::size_t limit = q.limit(o);
  const auto rows = from_store(
      read_store(s).samples().attitude_page(unit, q.time("from"), q.time("to"), after, limit + 1),
      "samples");
  const std::size_t n = std::min(rows.size(), limit);
  char cursor[40] = "";
  if (rows.size() > limit) std::snprintf(cursor, sizeof cursor, "%.17g", rows[limit - 1].time);
  const std::vector<const telemetry::AuxSample*> aux = aux_of_rows(rows, n, unit, s);
  if (format == "csv") return samples_csv(unit, rows, aux, cursor, q);
  json list = json::array();
  for (std::size_t i = 0; i < n; ++i) {
    const auto& a = rows[i];
    list.push_back({{"time", format_iso8601(a.time)},
                    {"t", a.time},
                    {"q", {a.q.q0, a.q.q1, a.q.q2, a.q.q3}},
                    {"valid", a.valid},
                    {"mode", a.mode},
                    {"aux", aux_json(aux[i])}});
  }
  return reply(
      200,
      {{"unit", unit}, {"samples", list}, {"next_cursor", *cursor ? json(cursor) : json(nullptr)}});
}

Response list_jobs(const Query& q, ServiceView& s) {
  if (auto bad = q.only({"state"})) throw *bad;
  const std::string state_text = q.text("state");
  const auto state = store::parse_job_state(state_text);
  if (!state_text.empty() && !state) throw BadParameter{"state", "queued, running, done or failed"};
  // Each job's orbit number from one read of the orbits, not a lookup per job.
  std::map<store::OrbitId, std::uint32_t> number_of;
  for (const auto& o : from_store(read_store(s).orbits().all(), "orbits"))
    number_of[o.id] = o.number;
  json list = json::array();
  for (const auto& j : from_store(read_store(s).jobs().all(), "jobs")) {
    if (state && j.state != *state) continue;
    json item = job_json(j);
    const auto number = number_of.find(j.orbit_id);
    item["orbit"] = number != number_of.end() ? json(number->second) : json(nullptr);
    item["orbit_id"] = j.orbit_id;
    list.push_back(std::move(item));
  }
  return reply(200, {{"jobs", list}});
}

Response list_links(ServiceView& s) {
  json list = json::array();
  for (const LinkStatus& l : s.links()) {
    list.push_back(
        {{"name", l.name},
         {"kind", std::string(link_kind_name(l.kind))},
         {"state", std::string(link_state_name(l.state))},
         {"counters", link::counters_json(l.counters)},
         {"last_data_time", l.last_data_time.empty() ? json(nullptr) : json(l.last_data_time)},
         {"accept_errors", l.accept_errors},
         {"last_error", l.last_error.empty() ? json(nullptr) : json(l.last_error)}});
  }
  return reply(200, {{"links", list}});
}

// A link's rates over time: per interval between the daemon's snapshots of its
// counters (start_unix to time_unix), each counter's increase over its seconds.
Response link_rates(const std::string& name, const Query& q, const ServiceView& s) {
  if (auto bad = q.only({"from"})) throw *bad;
  const std::vector<LinkCountersAt> points = s.link_history(name);
  if (points.empty()) return error(404, "not_found", "no link " + name);
  const std::optional<double> from = q.time("from");
  using Counter = std::uint64_t LinkCountersAt::*;
  const std::pair<const char*, Counter> counters[] = {
      {"bytes_per_s", &LinkCountersAt::bytes},
      {"cadus_per_s", &LinkCountersAt::cadus},
      {"frames_per_s", &LinkCountersAt::frames},
      {"frame_errors_per_s", &LinkCountersAt::frame_errors},
      {"packets_per_s", &LinkCountersAt::packets},
      {"packets_missing_per_s", &LinkCountersAt::packets_missing},
      {"samples_per_s", &LinkCountersAt::samples}};
  json body = {{"link", name},
               {"step_s", kLinkHistoryStep_s},
               {"kept_s", kLinkHistoryStep_s * static_cast<double>(kLinkHistoryPoints)},
               {"start_unix", json::array()},
               {"time_unix", json::array()},
               {"columns", json::array()}};
  for (const auto& [column, member] : counters) {
    body["columns"].push_back(column);
    body[column] = json::array();
  }
  for (std::size_t i = 1; i < points.size(); ++i) {
    const LinkCountersAt &a = points[i - 1], &b = points[i];
    const double seconds = b.time - a.time;
    if (!(seconds > 0) || (from && b.time < *from)) continue;
    body["start_unix"].push_back(a.time);
    body["time_unix"].push_back(b.time);
    for (const auto& [column, member] : counters) {
      // Counters only grow; a smaller one would be a restarted count, not a rate.
      const double grown = b.*member >= a.*member ? static_cast<double>(b.*member - a.*member) : 0;
      body[column].push_back(grown / seconds);
    }
  }
  return reply(200, body);
}

// GET /api/v1/units: each unit with its sample count.
Response list_units(ServiceView& s) {
  json list = json::array();
  for (const auto& [name, n] : from_store(read_store(s).samples().units(), "units")) {
    list.push_back({{"name", name}, {"samples", n}});
  }
  return reply(200, {{"units", list}});
}

// GET /api/v1/missions: the store's missions, and the one a request without
// mission= reads (the service's own).
Response list_missions(ServiceView& s) {
  json list = json::array();
  for (const std::string& name : from_store(read_store(s).missions(), "missions")) {
    list.push_back({{"name", name}});
  }
  return reply(200, {{"missions", list}, {"default", read_store(s).mission()}});
}

// The view of the mission a request names (mission=), when it is not the service's
// own: null for the service's own; kNotFound for a mission the store lacks, and
// MissionView::open's errors.
Result<std::unique_ptr<MissionView>> view_of(const Query& q, ServiceView& s) {
  if (q.mission().empty() || q.mission() == read_store(s).mission())
    return std::unique_ptr<MissionView>();
  const auto known = from_store(read_store(s).missions(), "missions");
  if (std::find(known.begin(), known.end(), q.mission()) == known.end()) {
    return make_error(ErrorKind::kNotFound, "no mission " + q.mission() +
                                                " in the store (GET /api/v1/missions lists them)");
  }
  return MissionView::open(s, q.mission());
}

// GET /healthz (liveness) and /readyz (readiness): 200 while nothing stands in the
// way, else 503 with the reasons, so a supervisor (systemd's watchdog, a load balancer,
// Kubernetes' probes) and an operator both see why.
Response health_reply(ServiceView& s, bool readiness) {
  ServiceHealth h = s.health();
  json body = json::object();
  if (const auto store = s.connection(false)) {
    body["schema_version"] = store.value()->schema_version();
  } else {
    // The store cannot even be opened: the daemon cannot make progress. The reason,
    // with its path, goes to the log; the client, unauthenticated, gets none of it.
    s.log_error("healthz: " + store.error());
    h.failing.emplace_back("the store cannot be opened (the log says why)");
  }
  json problems = json::array();
  for (const std::string& p : h.failing) problems.push_back(p);
  if (readiness) {
    for (const std::string& p : h.not_ready) problems.push_back(p);
  }
  body["status"] = problems.empty() ? "ok" : (h.failing.empty() ? "not_ready" : "failing");
  if (!problems.empty()) body["problems"] = problems;
  return reply(problems.empty() ? 200 : 503, body);
}

// Who may call an endpoint: anyone; a reader (a token only where the config sets
// tokens_for_reads); an operator (acknowledge, shelve); an admin (reprocess, analyses).
enum class Access { kPublic, kRead, kOperate, kAdmin };

std::optional<Role> needed_role(Access a, const ApiOptions& o) {
  switch (a) {
    case Access::kPublic:
      return std::nullopt;
    case Access::kRead:
      return o.access.tokens_for_reads ? std::optional<Role>(Role::kRead) : std::nullopt;
    case Access::kOperate:
      return Role::kOperate;
    case Access::kAdmin:
      return Role::kAdmin;
  }
  return Role::kAdmin;
}

// What an endpoint's handler is given: the request, its query (mission= taken out),
// the path's segments, the view of the mission it reads and who asks.
struct Call {
  const Request& request;
  const Query& query;
  const std::vector<std::string>& parts;
  ServiceView& view;
  const ApiOptions& options;
  const std::optional<ApiToken>& who;
  const HttpMetrics* metrics;
};

// One endpoint of the API.
struct Route {
  std::string_view method;   // GET (which answers HEAD too) or POST
  std::string_view pattern;  // as the OpenAPI document writes it; a {...} segment is any one
  Access access;
  bool heavy;  // computed: run on the analysis pool, never on an I/O thread (is_computed)
  Response (*handler)(const Call&);
};

void no_parameters(const Query& q) {
  if (auto bad = q.only({})) throw *bad;
}

// Every endpoint, one row each. A path's first matching pattern decides (literal
// segments come before a {...} in the same place); the OpenAPI document lists the same
// rows (a test holds them equal).
const Route kRoutes[] = {
    {"GET", "/healthz", Access::kPublic, false,
     [](const Call& c) { return health_reply(c.view, false); }},
    {"GET", "/readyz", Access::kPublic, false,
     [](const Call& c) { return health_reply(c.view, true); }},
    {"GET", "/metrics", Access::kRead, false,
     [](const Call& c) -> Response {
       return {200, "text/plain; version=0.0.4",
               c.view.metrics_text() + (c.metrics ? c.metrics->text() : "")};
     }},
    {"GET", "/api/v1/openapi.json", Access::kRead, false,
     [](const Call&) -> Response {
       return {200, "application/json", openapi_document()};
     }},
    {"GET", "/api/v1/orbits", Access::kRead, false,
     [](const Call& c) { return list_orbits(c.query, c.view, c.options); }},
    {"GET", "/api/v1/orbits/latest", Access::kRead, false,
     [](const Call& c) {
       no_parameters(c.query);
       return latest_orbit(c.view);
     }},
    {"GET", "/api/v1/orbits/{n}", Access::kRead, false,
     [](const Call& c) {
       const store::OrbitRecord orbit = find_orbit(c.parts[3], c.view, "orbit");
       no_parameters(c.query);
       return get_orbit(orbit, c.view);
     }},
    {"POST", "/api/v1/orbits/{n}/reprocess", Access::kAdmin, false,
     [](const Call& c) { return reprocess(find_orbit(c.parts[3], c.view, "orbit"), c.view); }},
    {"GET", "/api/v1/orbits/{n}/series", Access::kRead, true,
     [](const Call& c) {
       return orbit_series(find_orbit(c.parts[3], c.view, "orbit"), c.query, c.view);
     }},
    {"POST", "/api/v1/analyses", Access::kAdmin, true,
     [](const Call& c) { return analyse(c.request, c.view, c.options); }},
    {"GET", "/api/v1/units", Access::kRead, false,
     [](const Call& c) { return list_units(c.view); }},
    {"GET", "/api/v1/units/{name}/samples", Access::kRead, true,
     [](const Call& c) { return samples(c.parts[3], c.query, c.view, c.options); }},
    {"GET", "/api/v1/links", Access::kRead, false,
     [](const Call& c) { return list_links(c.view); }},
    {"GET", "/api/v1/links/{name}/rates", Access::kRead, false,
     [](const Call& c) { return link_rates(c.parts[3], c.query, c.view); }},
    {"GET", "/api/v1/jobs", Access::kRead, false,
     [](const Call& c) { return list_jobs(c.query, c.view); }},
    {"GET", "/api/v1/missions", Access::kRead, false,
     [](const Call& c) { return list_missions(c.view); }},
    {"GET", "/api/v1/alerts", Access::kRead, false,
     [](const Call& c) { return list_alerts(c.query, c.view, c.options); }},
    {"GET", "/api/v1/alerts/{id}", Access::kRead, false,
     [](const Call& c) { return alert_by_id(c.parts[3], c.query, c.view); }},
    {"POST", "/api/v1/alerts/{id}/ack", Access::kOperate, false,
     [](const Call& c) { return alert_action(c.parts[3], "ack", c.request, c.view, c.who); }},
    {"POST", "/api/v1/alerts/{id}/shelve", Access::kOperate, false,
     [](const Call& c) { return alert_action(c.parts[3], "shelve", c.request, c.view, c.who); }},
    {"GET", "/api/v1/alert-rules", Access::kRead, false,
     [](const Call& c) { return alert_rules(c.query, c.view); }},
    {"GET", "/api/v1/figures", Access::kRead, false,
     [](const Call& c) { return list_figures(c.query, c.view); }},
    {"GET", "/api/v1/trends", Access::kRead, false,
     [](const Call& c) { return trends(c.query, c.view); }},
};

bool matches(std::string_view pattern, const std::vector<std::string>& parts) {
  std::size_t i = 0;
  while (!pattern.empty()) {
    pattern.remove_prefix(1);  // the '/'
    const std::string_view segment = pattern.substr(0, pattern.find('/'));
    pattern.remove_prefix(segment.size());
    if (i == parts.size() || (!segment.starts_with('{') && segment != parts[i])) return false;
    ++i;
  }
  return i == parts.size();
}

// The endpoint of a method and path, or none; and the methods the path takes (for a
// 405's and an OPTIONS' Allow), empty when no endpoint has the path.
struct Found {
  const Route* route = nullptr;
  std::string allow;
};

Found find_route(std::string_view method, const std::vector<std::string>& parts) {
  const bool get = method == "GET" || method == "HEAD";
  Found f;
  std::string_view pattern;  // the path's first matching pattern
  for (const Route& r : kRoutes) {
    if (!matches(r.pattern, parts) || (!pattern.empty() && r.pattern != pattern)) continue;
    pattern = r.pattern;
    f.allow +=
        (f.allow.empty() ? "" : ", ") + std::string(r.method == "GET" ? "GET, HEAD" : r.method);
    if (r.method == method || (get && r.method == "GET")) f.route = &r;
  }
  return f;
}

Response route(const Request& r, ServiceView& service, const ApiOptions& o,
               const HttpMetrics* metrics) {
  const auto qmark = r.target.find('?');
  const std::string_view path = std::string_view(r.target).substr(0, qmark);
  if (!is_valid_utf8(path)) return error(400, "bad_path", "the path is not UTF-8");
  auto parsed =
      Query::parse(qmark == std::string::npos ? std::string_view()
                                              : std::string_view(r.target).substr(qmark + 1));
  if (!parsed) return error(400, "bad_parameter", parsed.error());
  parsed.value().take_mission();
  const Query& q = parsed.value();
  const auto split = split_path(path);
  if (!split) return error(400, "bad_path", "a path segment is not UTF-8 once percent-decoded");
  const auto& parts = *split;
  const bool get = r.method == "GET" || r.method == "HEAD";
  // 405 with the methods the path takes (RFC 9110 §15.5.6).
  auto wrong_method = [&](const std::string& allow) {
    Response res =
        error(405, "method_not_allowed", r.method + " is not allowed on " + std::string(path));
    res.headers.emplace_back("Allow", allow);
    return res;
  };

  if (auto page = console_answer(path, r))
    return get ? *std::move(page) : wrong_method("GET, HEAD");
  const Found found = find_route(r.method, parts);
  if (found.route == nullptr) {
    if (found.allow.empty())
      return error(404, "not_found", "no such endpoint: " + std::string(path));
    return wrong_method(found.allow);
  }
  const Route& endpoint = *found.route;
  std::optional<ApiToken> who;
  // The daemon's own health, for a supervisor: no token, no mission.
  if (endpoint.access == Access::kPublic)
    return endpoint.handler({r, q, parts, service, o, who, metrics});
  // Who asks is settled before any mission is looked up, so that an anonymous client
  // cannot tell the store's missions from the answers (401 whatever mission= names).
  if (auto refused = refuse(r, o, needed_role(endpoint.access, o), who)) return *refused;
  auto other = view_of(q, service);
  if (!other && other.kind() == ErrorKind::kNotFound) return error(404, "not_found", other.error());
  // Anything else is the store's: 503 while it is busy or away, else 500 (routed).
  if (!other) throw store_failure("the mission's view", other.failure());
  ServiceView& s = other.value() ? *other.value() : service;
  return endpoint.handler({r, q, parts, s, o, who, metrics});
}

}  // namespace

Result<store::Store*> ServiceView::mission_store(const std::string& mission, bool primary) {
  (void)primary;
  return make_error("this service reads its own mission only, not " + mission);
}

bool is_computed(const Request& r) {
  const std::string_view path = std::string_view(r.target).substr(0, r.target.find('?'));
  const auto parts = split_path(path);
  if (!parts) return false;
  const Found found = find_route(r.method, *parts);
  return found.route != nullptr && found.route->heavy;
}

std::vector<Endpoint> endpoints() {
  std::vector<Endpoint> out;
  for (const Route& r : kRoutes) out.push_back({r.method, r.pattern, r.heavy});
  return out;
}

std::string next_request_id() {
  static const long long start = static_cast<long long>(unix_now());
  static std::atomic<std::uint64_t> n{0};
  // Appended, not "r" + ...: GCC 12 at -O3 warns falsely (-Wrestrict) on the latter.
  std::string id = "r";
  id += std::to_string(start);
  id += '-';
  id += std::to_string(++n);
  return id;
}

namespace {

bool origin_allowed(const std::string& origin, const ApiOptions& o) {
  if (origin.empty()) return false;
  return std::any_of(o.cors_origins.begin(), o.cors_origins.end(), [&](const std::string& allowed) {
    return allowed == "*" || allowed == origin;
  });
}

// OPTIONS: the methods the API takes and, for an allowed origin, a browser's CORS
// preflight answered.
Response options_reply(const Request& r, const ApiOptions& o) {
  Response res{204, "text/plain", ""};
  // The methods of the path's endpoint; for a path of none (the console's pages among
  // them), what the API takes at all.
  const auto parts = split_path(std::string_view(r.target).substr(0, r.target.find('?')));
  std::string methods = parts ? find_route("OPTIONS", *parts).allow : std::string();
  if (methods.empty()) methods = "GET, HEAD, POST";
  res.headers.emplace_back("Allow", methods + ", OPTIONS");
  if (origin_allowed(r.origin, o)) {
    res.headers.emplace_back("Access-Control-Allow-Methods", methods);
    res.headers.emplace_back("Access-Control-Allow-Headers", "Authorization, Content-Type");
    res.headers.emplace_back("Access-Control-Max-Age", "600");
  }
  return res;
}

// A page of an allowed origin may read the answer; Vary tells caches that the answer
// depends on the origin.
void allow_origin(const Request& r, const ApiOptions& o, Response& res) {
  if (o.cors_origins.empty()) return;
  res.headers.emplace_back("Vary", "Origin");
  if (origin_allowed(r.origin, o))
    res.headers.emplace_back("Access-Control-Allow-Origin", r.origin);
}

// The route's answer, or the error a failure inside it turns into.
Response routed(const Request& request, ServiceView& service, const ApiOptions& options,
                const HttpMetrics* metrics) {
  // What the failure was goes to the log only: a library's text can show paths and
  // internals to a client that has no business with them.
  const auto internal = [&](const std::string& what) {
    const std::string id = request.id.empty() ? next_request_id() : request.id;
    const std::string path = request.target.substr(0, request.target.find('?'));
    service.log_error("request " + id + ": " + request.method + " " + escape_control(path) + ": " +
                      what);
    return error(500, "internal", "the request failed inside the service; its log names it " + id);
  };
  try {
    return route(request, service, options, metrics);
  } catch (const BadParameter& b) {
    return error(400, "bad_parameter", b.name + ": " + b.why);
  } catch (EarlyAnswer& a) {
    return std::move(a.response);
  } catch (const StoreFailure& f) {
    try {
      if (!f.transient()) return internal("the store failed: " + f.what);
      const bool busy = f.kind == ErrorKind::kBusy;
      const std::string id = request.id.empty() ? next_request_id() : request.id;
      service.log_error("request " + id + ": the store is " + (busy ? "busy" : "unavailable") +
                        ": " + f.what);
      Response res = error(503, busy ? "store_busy" : "store_unavailable",
                           std::string("the store is ") +
                               (busy ? "busy" : "unavailable (the daemon reconnects)") +
                               "; try again (the log names " + id + ")");
      res.headers.emplace_back("Retry-After", busy ? "1" : "5");
      return res;
    } catch (...) {
      return {500, "application/json",
              R"({"error":{"code":"internal","message":"the request failed"}})"};
    }
  } catch (const std::exception& e) {
    try {
      return internal(e.what());
    } catch (...) {
      return {500, "application/json",
              R"({"error":{"code":"internal","message":"the request failed"}})"};
    }
  } catch (...) {
    return {500, "application/json",
            R"({"error":{"code":"internal","message":"the request failed"}})"};
  }
}

}  // namespace

Response handle_request(const Request& request, ServiceView& service, const ApiOptions& options,
                        const HttpMetrics* metrics) {
  Response res = request.method == "OPTIONS" ? options_reply(request, options)
                                             : routed(request, service, options, metrics);
  allow_origin(request, options, res);
  return res;
}

void HttpMetrics::record(int status, double seconds) {
  ++requests;
  if (status >= 500) {
    ++errors_5xx;
  } else if (status >= 400) {
    ++errors_4xx;
  }
  std::size_t b = 0;
  while (b < std::size(kBuckets) && seconds > kBuckets[b]) ++b;
  ++bucket_counts[b];
  latency_sum_us += static_cast<std::uint64_t>(seconds * 1e6);
}

std::string HttpMetrics::text() const {
  std::string t;
  char line[160];
  auto add = [&](const char* fmt, auto... v) {
    std::snprintf(line, sizeof line, fmt, v...);
    t += line;
  };
  t += "# HELP staracc_http_requests_total HTTP requests answered.\n# TYPE "
       "staracc_http_requests_total counter\n";
  add("staracc_http_requests_total %llu\n", static_cast<unsigned long long>(requests.load()));
  t += "# HELP staracc_http_errors_total HTTP requests answered with an error status, by class.\n"
       "# TYPE staracc_http_errors_total counter\n";
  add("staracc_http_errors_total{class=\"4xx\"} %llu\n",
      static_cast<unsigned long long>(errors_4xx.load()));
  add("staracc_http_errors_total{class=\"5xx\"} %llu\n",
      static_cast<unsigned long long>(errors_5xx.load()));
  t += "# HELP staracc_http_accept_errors_total Connections the API could not accept (out of "
       "descriptors).\n"
       "# TYPE staracc_http_accept_errors_total counter\n";
  add("staracc_http_accept_errors_total %llu\n",
      static_cast<unsigned long long>(accept_errors.load()));
  t += "# HELP staracc_http_handler_exceptions_total Connections ended by an exception in the "
       "server (each a bug to report; the server goes on).\n"
       "# TYPE staracc_http_handler_exceptions_total counter\n";
  add("staracc_http_handler_exceptions_total %llu\n",
      static_cast<unsigned long long>(handler_exceptions.load()));
  t += "# HELP staracc_http_answers_held_bytes Answers built and not yet read by their clients.\n"
       "# TYPE staracc_http_answers_held_bytes gauge\n";
  add("staracc_http_answers_held_bytes %llu\n",
      static_cast<unsigned long long>(answers_held_bytes.load()));
  t += "# HELP staracc_http_request_seconds Time to answer a request.\n# TYPE "
       "staracc_http_request_seconds histogram\n";
  std::uint64_t cumulative = 0;
  for (std::size_t b = 0; b < std::size(kBuckets); ++b) {
    cumulative += bucket_counts[b].load();
    add("staracc_http_request_seconds_bucket{le=\"%g\"} %llu\n", kBuckets[b],
        static_cast<unsigned long long>(cumulative));
  }
  cumulative += bucket_counts[std::size(kBuckets)].load();
  add("staracc_http_request_seconds_bucket{le=\"+Inf\"} %llu\n",
      static_cast<unsigned long long>(cumulative));
  add("staracc_http_request_seconds_sum %.6f\n", static_cast<double>(latency_sum_us.load()) / 1e6);
  add("staracc_http_request_seconds_count %llu\n", static_cast<unsigned long long>(cumulative));
  return t;
}

}  // namespace staracc::api
