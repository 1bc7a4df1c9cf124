#pragma once
// The stored shapes of alerts (schema/sql/004_alerts.sql): what lib/alerts decides and
// the API shows. Plain data; the rules and the state machine are in lib/alerts.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace staracc::store {

// One (rule, subject) evaluated on its own: live alerts and backfill alerts apart.
struct AlertKey {
  std::string rule, subject;
  bool backfill = false;
};

// Where a (rule, subject) stands between evaluations.
struct AlertTrack {
  int breach_streak = 0;  // consecutive evaluations out of limits
  int clear_streak = 0;   // consecutive evaluations within the clear value, while open
  std::optional<std::uint32_t> last_orbit;
};

struct AlertRecord {
  std::int64_t id = 0;
  std::string rule, subject;
  bool backfill = false;
  std::string severity;  // warning, critical
  std::string state;     // open, cleared (acknowledged and shelved are open alerts)
  std::string opened_at, updated_at, cleared_at;
  std::optional<std::uint32_t> first_orbit, last_orbit;
  double last_value = 0, peak_value = 0, limit_value = 0;
  std::int64_t count = 0;  // evaluations while open, the opening one included
  std::string message;
  std::string acked_by, acked_at, ack_comment;
  std::optional<double> shelved_until;  // unix seconds
  std::string shelved_by, shelve_comment;
};

struct AlertEvent {
  std::int64_t id = 0, alert_id = 0;
  std::string at, kind, severity;  // kind: open, update, escalate, clear, ack, shelve, unshelve
  std::optional<std::uint32_t> orbit;
  std::optional<double> value;
  std::string actor;    // who acknowledged or shelved; empty for the rules' own events
  std::string comment;  // the operator's comment, or the rule's message of the moment
};

// One webhook notification of one event to one URL.
struct Delivery {
  std::int64_t id = 0, event_id = 0, alert_id = 0;
  std::string url, idempotency_key, state;  // pending, delivered, expired
  int attempts = 0;
  double created_at = 0, next_attempt_at = 0;
  std::string last_error, delivered_at, event_kind;
};

// What one evaluation does to an alert; the store applies it in one transaction.
struct AlertStep {
  AlertTrack track;
  enum class Change { kNone, kOpen, kUpdate, kEscalate, kClear } change = Change::kNone;
  std::string severity;  // after the change
  double value = 0, limit = 0;
  double peak = 0;  // the value furthest out of limits while open, this one included
  std::string message;
  bool notify = false;  // send the event to the webhooks
};

// Decides the step from the track and the open alert (null when none is open).
using AlertDecision = std::function<AlertStep(const AlertTrack& track, const AlertRecord* open)>;

// One (rule, subject) to evaluate and how to decide its step.
struct AlertRequest {
  AlertKey key;
  AlertDecision decide;
};

struct AlertFilter {
  std::string state;                      // open, acknowledged, shelved, cleared; empty for all
  std::string severity;                   // warning, critical; empty for both
  std::string since;                      // ISO 8601: updated at or after
  std::optional<std::int64_t> before_id;  // paging: ids below this
  std::size_t limit = 100;
  double now_unix = 0;  // for "shelved"
};

// What applying a step did: the alert after it and the event written (none for kNone).
struct AlertTransition {
  AlertRecord alert;
  AlertEvent event;
};

}  // namespace staracc::store
