// SPDX-License-Identifier: Apache-2.0
#include "staracc/alerts/alert_json.hpp"

#include <nlohmann/json.hpp>

#include "staracc/core/time.hpp"

namespace staracc::alerts {
namespace {

using nlohmann::json;

json text_or_null(const std::string& s) { return s.empty() ? json(nullptr) : json(s); }

template <class Enum>
json name_json(std::string_view (*name_of)(Enum), Enum e) {
  return std::string(name_of(e));
}

template <class T>
json optional_json(const std::optional<T>& v) {
  return v ? json(*v) : json(nullptr);
}

}  // namespace

store::AlertView view_of(const store::AlertRecord& a, double now_unix) {
  using store::AlertView;
  if (a.state == store::AlertState::kCleared) return AlertView::kCleared;
  if (a.shelved_until && *a.shelved_until > now_unix) return AlertView::kShelved;
  return a.acked_at.empty() ? AlertView::kOpen : AlertView::kAcknowledged;
}

json alert_json(const store::AlertRecord& a, double now_unix) {
  return {{"id", a.id},
          {"rule", a.rule},
          {"subject", a.subject},
          {"severity", name_json(store::severity_name, a.severity)},
          {"state", name_json(store::alert_view_name, view_of(a, now_unix))},
          {"backfill", a.backfill},
          {"message", a.message},
          {"opened_at", a.opened_at},
          {"updated_at", a.updated_at},
          {"cleared_at", text_or_null(a.cleared_at)},
          // The orbits' on-board numbers for people, their ids for links (docs/store.md).
          {"first_orbit", optional_json(a.first_orbit_number)},
          {"first_orbit_id", optional_json(a.first_orbit)},
          {"last_orbit", optional_json(a.last_orbit_number)},
          {"last_orbit_id", optional_json(a.last_orbit)},
          {"last_value", a.last_value},
          {"peak_value", a.peak_value},
          {"limit", a.limit_value},
          {"count", a.count},
          {"ack", a.acked_at.empty() ? json(nullptr)
                                     : json{{"by", a.acked_by},
                                            {"at", a.acked_at},
                                            {"comment", text_or_null(a.ack_comment)}}},
          {"shelved", a.shelved_until && *a.shelved_until > now_unix
                          ? json{{"until", format_iso8601(*a.shelved_until)},
                                 {"by", a.shelved_by},
                                 {"comment", text_or_null(a.shelve_comment)}}
                          : json(nullptr)}};
}

json event_json(const store::AlertEvent& e) {
  return {{"id", e.id},
          {"at", e.at},
          {"kind", name_json(store::event_kind_name, e.kind)},
          {"severity", name_json(store::severity_name, e.severity)},
          {"orbit", optional_json(e.orbit_number)},
          {"orbit_id", optional_json(e.orbit)},
          {"value", optional_json(e.value)},
          {"by", text_or_null(e.actor)},
          {"comment", text_or_null(e.comment)}};
}

json delivery_json(const store::Delivery& d) {
  return {{"url", d.url},
          {"event_id", d.event_id},
          {"event", name_json(store::event_kind_name, d.event_kind)},
          {"idempotency_key", d.idempotency_key},
          {"state", name_json(store::delivery_state_name, d.state)},
          {"attempts", d.attempts},
          {"next_attempt_at", d.state == store::DeliveryState::kPending
                                  ? json(format_iso8601(d.next_attempt_at))
                                  : json(nullptr)},
          {"last_error", text_or_null(d.last_error)},
          {"delivered_at", text_or_null(d.delivered_at)}};
}

json notification_json(const store::AlertRecord& a, const store::AlertEvent& e,
                       const std::string& idempotency_key,
                       const std::optional<store::OrbitRecord>& orbit,
                       const std::string& console_url) {
  json console = {{"alert", console_url + "/alerts/" + std::to_string(a.id)}};
  if (e.orbit) console["orbit"] = console_url + "/orbits/@" + std::to_string(*e.orbit);
  json on_board = nullptr;
  if (orbit) {
    on_board = {{"start", format_iso8601(orbit->start)},
                {"end", orbit->end ? json(format_iso8601(*orbit->end)) : json(nullptr)}};
  }
  return {{"idempotency_key", idempotency_key},
          {"console", std::move(console)},
          {"orbit_time", std::move(on_board)},
          {"event", name_json(store::event_kind_name, e.kind)},
          {"at", e.at},
          {"alert",
           {{"id", a.id},
            {"rule", a.rule},
            {"subject", a.subject},
            {"severity", name_json(store::severity_name, e.severity)},
            {"backfill", a.backfill},
            {"orbit", optional_json(e.orbit_number)},
            {"orbit_id", optional_json(e.orbit)},
            {"value", optional_json(e.value)},
            {"limit", a.limit_value},
            {"opened_at", a.opened_at},
            {"message", e.comment}}}};
}

}  // namespace staracc::alerts
