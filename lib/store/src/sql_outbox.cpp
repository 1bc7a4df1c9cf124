// SPDX-License-Identifier: Apache-2.0
// The webhook outbox in SQL: rows written in the alert's transaction
// (sql_alerts.cpp), delivered one at a time per URL.

#include "repositories.hpp"

namespace staracc::store {
namespace {

constexpr const char* kDeliveryColumns =
    "d.id, d.event_id, e.alert_id, d.url, d.idempotency_key, d.state, d.attempts, d.created_at, "
    "d.next_attempt_at, d.last_error, d.delivered_at, e.kind";

Delivery delivery_of(const sql::Statement& s) {
  Delivery d;
  d.id = s.column_int(0);
  d.event_id = s.column_int(1);
  d.alert_id = s.column_int(2);
  d.url = s.column_text(3);
  d.idempotency_key = s.column_text(4);
  d.state = parse_delivery_state(s.column_text(5)).value_or(DeliveryState::kPending);
  d.attempts = static_cast<int>(s.column_int(6));
  d.created_at = s.column_double(7);
  d.next_attempt_at = s.column_double(8);
  d.last_error = s.column_text(9);
  d.delivered_at = s.column_text(10);
  d.event_kind = parse_event_kind(s.column_text(11)).value_or(AlertEventKind::kUpdate);
  return d;
}

// The mission's outbox rows: those of its alerts' events.
constexpr const char* kOfMission =
    "event_id IN (SELECT e.id FROM alert_event e JOIN alert a ON a.id = e.alert_id "
    "WHERE a.mission_id = {mission})";

}  // namespace

Result<std::vector<Delivery>> SqlOutbox::of_alert(std::int64_t alert_id) const {
  return all_rows<Delivery>(db_,
                            scoped(std::string("SELECT ") + kDeliveryColumns +
                                       " FROM alert_outbox d JOIN alert_event e ON e.id = "
                                       "d.event_id WHERE e.alert_id = ?1 AND " +
                                       kOfMission + " ORDER BY d.id",
                                   mission_),
                            delivery_of, [&](sql::Statement& s) { s.bind(1, alert_id); });
}

Result<std::map<DeliveryState, std::int64_t>> SqlOutbox::counts() const {
  return counts_of(db_,
                   scoped(std::string("SELECT state, count(*) FROM alert_outbox WHERE ") +
                              kOfMission + " GROUP BY state",
                          mission_),
                   parse_delivery_state);
}

Result<std::vector<Delivery>> SqlOutbox::due(double now_unix, const std::string& url) const {
  // The oldest pending row of each URL, if it is due.
  return all_rows<Delivery>(
      db_,
      scoped(std::string("SELECT ") + kDeliveryColumns +
                 " FROM alert_outbox d JOIN alert_event e ON e.id = d.event_id "
                 "WHERE d.id IN (SELECT min(id) FROM alert_outbox WHERE state = 'pending' "
                 "AND (?2 = '' OR url = ?2) AND " +
                 kOfMission + " GROUP BY url) AND d.next_attempt_at <= ?1 ORDER BY d.id",
             mission_),
      delivery_of, [&](sql::Statement& s) {
        s.bind(1, now_unix);
        s.bind(2, url);
      });
}

Result<void> SqlOutbox::succeeded(std::int64_t id) {
  auto s = sql::Statement::prepare(
      db_,
      "UPDATE alert_outbox SET state = 'delivered', attempts = attempts + 1, "
      "delivered_at = ?1, last_error = NULL WHERE id = ?2");
  if (!s) return s.failure();
  s.value().bind(1, now_iso());
  s.value().bind(2, id);
  return s.value().run();
}

Result<void> SqlOutbox::failed(std::int64_t id, const std::string& error,
                               double next_attempt_unix) {
  auto s =
      sql::Statement::prepare(db_,
                              "UPDATE alert_outbox SET attempts = attempts + 1, last_error = ?1, "
                              "next_attempt_at = ?2 WHERE id = ?3");
  if (!s) return s.failure();
  s.value().bind(1, error);
  s.value().bind(2, next_attempt_unix);
  s.value().bind(3, id);
  return s.value().run();
}

Result<std::size_t> SqlOutbox::expire(double created_before_unix) {
  auto s = sql::Statement::prepare(
      db_, scoped(std::string("UPDATE alert_outbox SET state = 'expired' "
                              "WHERE state = 'pending' AND created_at < ?1 AND ") +
                      kOfMission,
                  mission_));
  if (!s) return s.failure();
  s.value().bind(1, created_before_unix);
  if (auto r = s.value().run(); !r) return r.failure();
  return static_cast<std::size_t>(db_.changes());
}

}  // namespace staracc::store
