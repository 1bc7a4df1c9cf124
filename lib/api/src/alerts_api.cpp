// SPDX-License-Identifier: Apache-2.0
#include "alerts_api.hpp"

#include <algorithm>
#include <limits>

#include "orbit_ref.hpp"
#include "staracc/alerts/alert_json.hpp"

namespace staracc::api {
namespace {

using nlohmann::json;

std::optional<std::int64_t> alert_id(const std::string& s) {
  std::int64_t v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc{} || p != s.data() + s.size() || v <= 0) return std::nullopt;
  return v;
}

// Alerts with their history as CSV: a row per event (open, update, escalate, ack,
// shelve, clear ...), each with its alert's columns, oldest event first within an
// alert; the next page of alerts in a Link header with the same filters.
Response alerts_csv(const std::vector<store::AlertRecord>& rows, std::size_t n, const Query& q,
                    ServiceView& s, double now) {
  std::string out =
      "alert_id,rule,subject,severity,state,first_orbit,last_orbit,limit,peak_value,event_at,"
      "event,event_severity,event_orbit,event_value,by,comment\n";
  auto orbit = [](const std::optional<std::uint32_t>& o) {
    return o ? std::to_string(*o) : std::string();
  };
  for (std::size_t i = 0; i < n; ++i) {
    const store::AlertRecord& a = rows[i];
    const std::string alert = std::to_string(a.id) + "," + csv_text(a.rule) + "," +
                              csv_text(a.subject) + "," +
                              std::string(store::severity_name(a.severity)) + "," +
                              std::string(store::alert_view_name(alerts::view_of(a, now))) + "," +
                              orbit(a.first_orbit_number) + "," + orbit(a.last_orbit_number) + "," +
                              csv_number(a.limit_value) + "," + csv_number(a.peak_value);
    for (const store::AlertEvent& e :
         from_store(read_store(s).alerts().events(a.id), "alert events")) {
      out += alert + "," + e.at + "," + std::string(store::event_kind_name(e.kind)) + "," +
             std::string(store::severity_name(e.severity)) + "," + orbit(e.orbit_number) + "," +
             (e.value ? csv_number(*e.value) : std::string()) + "," + csv_text(e.actor) + "," +
             csv_text(e.comment) + "\n";
    }
  }
  Response res = csv_attachment(std::move(out), "alerts");
  if (n < rows.size()) {
    link_next_csv_page(res, "/api/v1/alerts",
                       {"state", "severity", "since", "rule", "unit", "onboard_from", "onboard_to",
                        "orbit", "limit"},
                       q, std::to_string(rows[n - 1].id));
  }
  return res;
}

}  // namespace

Response list_alerts(const Query& q, ServiceView& s, const ApiOptions& o) {
  if (auto bad = q.only({"state", "severity", "since", "rule", "unit", "orbit", "onboard_from",
                         "onboard_to", "limit", "cursor", "format"}))
    throw *bad;
  const std::string format = q.text("format", "json");
  if (format != "json" && format != "csv") throw BadParameter{"format", "json or csv"};
  store::AlertFilter f;
  if (const std::string state = q.text("state"); !state.empty()) {
    const auto view = store::parse_alert_view(state);
    if (!view) {
      throw BadParameter{
          "state", "open, acknowledged, shelved, cleared or active (every alert not cleared)"};
    }
    f.view = *view;
  }
  if (const std::string severity = q.text("severity"); !severity.empty()) {
    f.severity = store::parse_severity(severity);
    if (!f.severity) throw BadParameter{"severity", "warning or critical"};
  }
  if (const auto since = q.time("since")) f.since = format_iso8601(*since);
  f.rule = q.text("rule");
  f.unit = q.text("unit");
  if (q.has("orbit")) f.orbit = find_orbit(q.text("orbit"), s, "orbit").id;
  f.onboard_from = q.time("onboard_from");
  f.onboard_to = q.time("onboard_to");
  if (q.has("cursor")) {
    f.before_id = alert_id(q.text("cursor"));
    if (!f.before_id) throw BadParameter{"cursor", "not a cursor this API gave"};
  }
  f.limit = q.limit(o) + 1;
  f.now_unix = unix_now();
  const auto rows = from_store(read_store(s).alerts().list(f), "alerts");
  if (format == "csv")
    return alerts_csv(rows, std::min(rows.size(), f.limit - 1), q, s, f.now_unix);
  json list = json::array();
  for (std::size_t i = 0; i < rows.size() && i + 1 < f.limit; ++i)
    list.push_back(alerts::alert_json(rows[i], f.now_unix));
  json body = {{"alerts", list}, {"next_cursor", nullptr}};
  if (rows.size() == f.limit) body["next_cursor"] = std::to_string(rows[f.limit - 2].id);
  return reply(200, body);
}

namespace {

// The alert with its history and deliveries, as `store` has it.
Response get_alert(std::int64_t id, store::Store& store) {
  const auto a = from_store(store.alerts().find(id), "alert");
  if (!a) return error(404, "not_found", "no alert " + std::to_string(id));
  json history = json::array();
  for (const auto& e : from_store(store.alerts().events(id), "alert events")) {
    history.push_back(alerts::event_json(e));
  }
  json deliveries = json::array();
  for (const auto& d : from_store(store.outbox().of_alert(id), "deliveries")) {
    deliveries.push_back(alerts::delivery_json(d));
  }
  return reply(200, {{"alert", alerts::alert_json(*a, unix_now())},
                     {"history", history},
                     {"deliveries", deliveries}});
}

// {"comment": "...", and for shelve "duration_s": seconds (0 unshelves)}. Who acts is
// the token's name; a "by" in the body, if given, must be that name.
Response act_on_alert(std::int64_t id, const std::string& action, const Request& r, ServiceView& s,
                      const std::string& who) {
  const json body = r.body.empty() ? json::object() : json::parse(r.body, nullptr, false);
  const bool shelve = action == "shelve";
  const std::string shape = shelve ? "{\"duration_s\", \"comment\"}" : "{\"comment\"}";
  if (body.is_discarded() || !body.is_object())
    return error(400, "bad_body", "the body must be a JSON object " + shape);
  for (const auto& [k, v] : body.items()) {
    if (k != "by" && k != "comment" && !(shelve && k == "duration_s")) {
      return error(400, "bad_body", "unknown field '" + k + "'");
    }
  }
  if (body.contains("by") && (!body["by"].is_string() || body["by"].get<std::string>() != who)) {
    return error(400, "bad_body", "'by' is the token's name ('" + who + "'): leave it out");
  }
  if (body.contains("comment") &&
      (!body["comment"].is_string() || body["comment"].get<std::string>().size() > 2000)) {
    return error(400, "bad_body", "'comment' must be a string of at most 2000 characters");
  }
  const std::string& by = who;
  const std::string comment = body.value("comment", "");
  std::optional<store::AlertRecord> done;
  const double now = unix_now();
  std::string line;
  if (shelve) {
    if (!body.contains("duration_s") || !body["duration_s"].is_number() ||
        body["duration_s"].get<double>() < 0 || body["duration_s"].get<double>() > 90 * 86400.0) {
      return error(400, "bad_body", "'duration_s' must be seconds from 0 (unshelve) to 90 days");
    }
    const double duration = body["duration_s"].get<double>();
    done =
        from_store(write_store(s).alerts().shelve(id, by, now + duration, comment, now), "shelve");
    line = duration > 0 ? "alert " + std::to_string(id) + " shelved by " + by + " until " +
                              format_iso8601(now + duration)
                        : "alert " + std::to_string(id) + " unshelved by " + by;
  } else {
    done = from_store(write_store(s).alerts().ack(id, by, comment), "acknowledge");
    line = "alert " + std::to_string(id) + " acknowledged by " + by;
  }
  if (!done) return error(404, "not_found", "no alert " + std::to_string(id));
  if (done->state != store::AlertState::kOpen) {
    return error(409, "conflict",
                 "alert " + std::to_string(id) + " has cleared; there is nothing to " +
                     (shelve ? "shelve" : "acknowledge"));
  }
  s.log_event(line + (comment.empty() ? "" : ": " + comment));
  return get_alert(id, write_store(s));  // what was written, not a replica behind it
}

// An alert's id in the path, or a 400 naming it.
std::int64_t id_in_path(const std::string& text) {
  const auto id = alert_id(text);
  if (!id) {
    throw EarlyAnswer{
        error(400, "bad_parameter", "alert id: '" + text + "' is not a whole number above 0")};
  }
  return *id;
}

}  // namespace

Response alert_by_id(const std::string& id, const Query& q, ServiceView& s) {
  const std::int64_t n = id_in_path(id);
  if (auto bad = q.only({})) throw *bad;
  return get_alert(n, read_store(s));
}

Response alert_action(const std::string& id, const std::string& action, const Request& r,
                      ServiceView& s, const std::optional<ApiToken>& who) {
  return act_on_alert(id_in_path(id), action, r, s, who ? who->name : "");
}

Response alert_rules(const Query& q, const ServiceView& s) {
  if (auto bad = q.only({})) throw *bad;
  const alerts::AlertConfig config = s.alert_rules();
  json rules = json::array();
  for (const alerts::Rule& r : config.rules) {
    json thresholds = json::object();
    for (const auto& [axis, t] : r.thresholds) {
      thresholds[axis] = {{"limit", t.limit},
                          {"clear", t.clear},
                          {"critical", t.critical ? json(*t.critical) : json(nullptr)}};
    }
    rules.push_back({{"name", r.name},
                     {"description", r.description},
                     {"enabled", r.enabled},
                     {"unit", r.value_unit},
                     {"direction", r.direction == alerts::Direction::kAbove ? "above" : "below"},
                     {"severity", store::severity_name(r.severity)},
                     {"persistence", r.persistence},
                     {"clear_after", r.clear_after},
                     {"thresholds", std::move(thresholds)}});
  }
  return reply(200, {{"rules", std::move(rules)}});
}

}  // namespace staracc::api
