// SPDX-License-Identifier: Apache-2.0
#pragma once
// The stored shapes of alerts (schema/sql/004_alerts.sql): what lib/alerts decides and
// the API shows. Plain data; the rules and the state machine are in lib/alerts.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace staracc::store {

// Each enum's names are those of the database (the schema's CHECKs) and the API.
enum class Severity : std::uint8_t { kWarning, kCritical };  // ordered: escalation goes up
enum class AlertState : std::uint8_t { kOpen, kCleared };    // acknowledged, shelved: open
enum class AlertEventKind : std::uint8_t {
  kOpen,
  kUpdate,
  kEscalate,
  kClear,  // the rules' own
  kAck,
  kShelve,
  kUnshelve  // an operator's
};
enum class DeliveryState : std::uint8_t { kPending, kDelivered, kExpired };

std::string_view severity_name(Severity severity);
std::string_view alert_state_name(AlertState state);
std::string_view event_kind_name(AlertEventKind kind);
std::string_view delivery_state_name(DeliveryState state);
std::optional<Severity> parse_severity(std::string_view name);
std::optional<AlertState> parse_alert_state(std::string_view name);
std::optional<AlertEventKind> parse_event_kind(std::string_view name);
std::optional<DeliveryState> parse_delivery_state(std::string_view name);

// One (rule, subject) evaluated on its own: live alerts and backfill alerts apart.
struct AlertKey {
  std::string rule, subject;
  bool backfill = false;
};

// Where a (rule, subject) stands between evaluations.
struct AlertTrack {
  int breach_streak = 0;  // consecutive evaluations out of limits
  int clear_streak = 0;   // consecutive evaluations within the clear value, while open
  std::optional<std::uint32_t> last_orbit;  // its id (OrbitRecord::id)
  // That orbit's on-board start, as read (not stored): orbits are newer by time, not
  // by id, which follows the order they arrived in.
  std::optional<double> last_orbit_start;
};

struct AlertRecord {
  std::int64_t id = 0;
  std::string rule, subject;
  bool backfill = false;
  Severity severity = Severity::kWarning;
  AlertState state = AlertState::kOpen;
  std::string opened_at, updated_at, cleared_at;
  // The orbits' ids (OrbitRecord::id), and their on-board numbers for people to read.
  std::optional<std::uint32_t> first_orbit, last_orbit;
  std::optional<std::uint32_t> first_orbit_number, last_orbit_number;
  double last_value = 0, peak_value = 0, limit_value = 0;
  std::int64_t count = 0;  // evaluations while open, the opening one included
  std::string message;
  std::string acked_by, acked_at, ack_comment;
  std::optional<double> shelved_until;  // unix seconds
  std::string shelved_by, shelve_comment;
};

struct AlertEvent {
  std::int64_t id = 0, alert_id = 0;
  std::string at;
  AlertEventKind kind = AlertEventKind::kOpen;
  Severity severity = Severity::kWarning;
  std::optional<std::uint32_t> orbit;         // its id (OrbitRecord::id)
  std::optional<std::uint32_t> orbit_number;  // and its on-board number
  std::optional<double> value;
  std::string actor;    // who acknowledged or shelved; empty for the rules' own events
  std::string comment;  // the operator's comment, or the rule's message of the moment
};

// One webhook notification of one event to one URL.
struct Delivery {
  std::int64_t id = 0, event_id = 0, alert_id = 0;
  std::string url, idempotency_key;
  DeliveryState state = DeliveryState::kPending;
  int attempts = 0;
  double created_at = 0, next_attempt_at = 0;
  std::string last_error, delivered_at;
  AlertEventKind event_kind = AlertEventKind::kOpen;
};

// What an evaluation read of a (rule, subject): its track (zero when none is stored)
// and its open alert.
struct TrackedAlert {
  AlertTrack track;
  std::optional<AlertRecord> open;
  std::optional<double> orbit_start;  // the start of the evaluation's orbit, if it has one
};

// What an evaluation writes for a (rule, subject): its track, and unless the change is
// kNone, the change to its alert. lib/alerts decides it (decide_step).
struct AlertWrite {
  AlertTrack track;
  enum class Change : std::uint8_t { kNone, kOpen, kUpdate, kEscalate, kClear };
  Change change = Change::kNone;
  Severity severity = Severity::kWarning;  // after the change
  double value = 0, limit = 0;
  double peak = 0;  // the value furthest out of limits while open, this one included
  std::string message;
  bool notify = false;  // send the event to the webhooks
};

// Which alerts a list shows: all, or those in one state as operators see them.
enum class AlertView : std::uint8_t {
  kAll,
  kActive,        // open, however handled
  kOpen,          // open, neither acknowledged nor shelved now
  kAcknowledged,  // open and acknowledged, not shelved now
  kShelved,       // open and shelved now
  kCleared
};
// "active", "open", "acknowledged", "shelved", "cleared" (the API's ?state= and an
// alert's "state"); kAll has no name.
std::string_view alert_view_name(AlertView view);
std::optional<AlertView> parse_alert_view(std::string_view name);

struct AlertFilter {
  AlertView view = AlertView::kAll;
  std::optional<Severity> severity;  // both when none
  std::string since;                 // ISO 8601: updated at or after
  std::string rule;                  // this rule only, when not empty
  std::string unit;  // subjects of this unit ("APS" matches "APS x"), when not empty
  std::optional<std::uint32_t> orbit;  // alerts whose orbits include this one (its id)
  // Alerts of orbits that overlap [onboard_from, onboard_to) in on-board time, unix
  // seconds (an archive stored today of last year's orbits).
  std::optional<double> onboard_from, onboard_to;
  std::optional<std::int64_t> before_id;  // paging: ids below this
  std::size_t limit = 100;
  double now_unix = 0;  // for whether an alert is shelved now
};

// What a write did to an alert: the alert after it and the event written.
struct AlertTransition {
  AlertRecord alert;
  AlertEvent event;
};

}  // namespace staracc::store
