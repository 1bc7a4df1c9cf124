// SPDX-License-Identifier: Apache-2.0
// The names of the store's enums: the schema's CHECKs (schema/sql/) and the API's
// documented values (docs/alerts.md, the OpenAPI document).

#include "staracc/core/enum_names.hpp"
#include "staracc/store/alert_records.hpp"
#include "staracc/store/jobs.hpp"
#include "staracc/store/orbits.hpp"
#include "staracc/store/samples.hpp"

namespace staracc::store {
namespace {

constexpr EnumNames<JobState, 4> kJobStates{{"queued", "running", "done", "failed"}};
constexpr EnumNames<SourceState, 3> kSourceStates{{"running", "complete", "failed"}};
constexpr EnumNames<CounterEventKind, 3> kCounterEvents{{"back", "repeat", "jump"}};

constexpr EnumNames<Severity, 2> kSeverities{{"warning", "critical"}};
constexpr EnumNames<AlertState, 2> kAlertStates{{"open", "cleared"}};
constexpr EnumNames<AlertEventKind, 7> kEventKinds{
    {"open", "update", "escalate", "clear", "ack", "shelve", "unshelve"}};
constexpr EnumNames<DeliveryState, 3> kDeliveryStates{{"pending", "delivered", "expired"}};
// kAll first, with no name: a list of every alert is asked by giving no state.
constexpr EnumNames<AlertView, 6> kAlertViews{
    {"", "active", "open", "acknowledged", "shelved", "cleared"}};

}  // namespace

std::string_view job_state_name(JobState state) { return kJobStates.name(state); }
std::string_view counter_event_name(CounterEventKind kind) { return kCounterEvents.name(kind); }
std::optional<CounterEventKind> parse_counter_event_kind(std::string_view name) {
  return kCounterEvents.parse(name);
}
std::optional<JobState> parse_job_state(std::string_view name) { return kJobStates.parse(name); }
std::string_view source_state_name(SourceState state) { return kSourceStates.name(state); }
std::optional<SourceState> parse_source_state(std::string_view name) {
  return kSourceStates.parse(name);
}

std::string_view severity_name(Severity severity) { return kSeverities.name(severity); }
std::string_view alert_state_name(AlertState state) { return kAlertStates.name(state); }
std::string_view event_kind_name(AlertEventKind kind) { return kEventKinds.name(kind); }
std::string_view delivery_state_name(DeliveryState state) { return kDeliveryStates.name(state); }
std::string_view alert_view_name(AlertView view) { return kAlertViews.name(view); }

std::optional<Severity> parse_severity(std::string_view name) { return kSeverities.parse(name); }
std::optional<AlertState> parse_alert_state(std::string_view name) {
  return kAlertStates.parse(name);
}
std::optional<AlertEventKind> parse_event_kind(std::string_view name) {
  return kEventKinds.parse(name);
}
std::optional<DeliveryState> parse_delivery_state(std::string_view name) {
  return kDeliveryStates.parse(name);
}
std::optional<AlertView> parse_alert_view(std::string_view name) {
  if (name.empty()) return std::nullopt;
  return kAlertViews.parse(name);
}

}  // namespace staracc::store
