// SPDX-License-Identifier: Apache-2.0
// The alerts repository in SQL: tracks, alerts, their events, and the outbox rows
// an evaluation writes, each evaluation in one transaction (docs/alerts.md).

#include "repositories.hpp"

#include <nlohmann/json.hpp>

#include "staracc/link/counters_json.hpp"

namespace staracc::store {
namespace {

constexpr const char* kAlertColumns =
    "id, rule, subject, backfill, severity, state, opened_at, updated_at, cleared_at, first_orbit, "
    "last_orbit, last_value, peak_value, limit_value, count, message, acked_by, acked_at, "
    "ack_comment, "
    "shelved_until, shelved_by, shelve_comment, "
    "(SELECT number FROM orbit WHERE id = alert.first_orbit), "
    "(SELECT number FROM orbit WHERE id = alert.last_orbit)";

std::optional<std::uint32_t> orbit_or_null(const sql::Statement& s, int i) {
  if (s.column_is_null(i)) return std::nullopt;
  return static_cast<std::uint32_t>(s.column_int(i));
}

AlertRecord alert_of(const sql::Statement& s) {
  AlertRecord a;
  a.id = s.column_int(0);
  a.rule = s.column_text(1);
  a.subject = s.column_text(2);
  a.backfill = s.column_int(3) != 0;
  // The schema's CHECKs hold these columns to the enums' names.
  a.severity = parse_severity(s.column_text(4)).value_or(Severity::kWarning);
  a.state = parse_alert_state(s.column_text(5)).value_or(AlertState::kOpen);
  a.opened_at = s.column_text(6);
  a.updated_at = s.column_text(7);
  a.cleared_at = s.column_text(8);
  a.first_orbit = orbit_or_null(s, 9);
  a.last_orbit = orbit_or_null(s, 10);
  a.last_value = s.column_double(11);
  a.peak_value = s.column_double(12);
  a.limit_value = s.column_double(13);
  a.count = s.column_int(14);
  a.message = s.column_text(15);
  a.acked_by = s.column_text(16);
  a.acked_at = s.column_text(17);
  a.ack_comment = s.column_text(18);
  a.shelved_until = s.column_optional_double(19);
  a.shelved_by = s.column_text(20);
  a.shelve_comment = s.column_text(21);
  a.first_orbit_number = orbit_or_null(s, 22);
  a.last_orbit_number = orbit_or_null(s, 23);
  return a;
}

constexpr const char* kEventColumns =
    "id, alert_id, at, kind, severity, orbit, value, actor, comment, "
    "(SELECT number FROM orbit WHERE id = alert_event.orbit)";

AlertEvent event_of(const sql::Statement& s) {
  AlertEvent e;
  e.id = s.column_int(0);
  e.alert_id = s.column_int(1);
  e.at = s.column_text(2);
  e.kind = parse_event_kind(s.column_text(3)).value_or(AlertEventKind::kUpdate);
  e.severity = parse_severity(s.column_text(4)).value_or(Severity::kWarning);
  e.orbit = orbit_or_null(s, 5);
  e.value = s.column_optional_double(6);
  e.actor = s.column_text(7);
  e.comment = s.column_text(8);
  e.orbit_number = orbit_or_null(s, 9);
  return e;
}

void bind_orbit(sql::Statement& s, int i, std::optional<std::uint32_t> orbit) {
  s.bind(i, orbit ? std::optional<std::int64_t>(*orbit) : std::nullopt);
}

AlertEventKind event_of_change(AlertWrite::Change c) {
  switch (c) {
    case AlertWrite::Change::kOpen:
      return AlertEventKind::kOpen;
    case AlertWrite::Change::kEscalate:
      return AlertEventKind::kEscalate;
    case AlertWrite::Change::kClear:
      return AlertEventKind::kClear;
    case AlertWrite::Change::kNone:
    case AlertWrite::Change::kUpdate:
      break;
  }
  return AlertEventKind::kUpdate;
}

Result<std::int64_t> insert_event(sql::Database& db, std::int64_t alert_id, const std::string& at,
                                  AlertEventKind kind, Severity severity,
                                  std::optional<std::uint32_t> orbit, std::optional<double> value,
                                  const std::string& actor, const std::string& comment) {
  auto s = sql::Statement::prepare(
      db,
      "INSERT INTO alert_event (alert_id, at, kind, severity, orbit, value, actor, comment) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, nullif(?7, ''), nullif(?8, '')) RETURNING id");
  if (!s) return s.failure();
  s.value().bind(1, alert_id);
  s.value().bind(2, at);
  s.value().bind(3, std::string(event_kind_name(kind)));
  s.value().bind(4, std::string(severity_name(severity)));
  bind_orbit(s.value(), 5, orbit);
  s.value().bind(6, value);
  s.value().bind(7, actor);
  s.value().bind(8, comment);
  return inserted_id(s.value());
}

template <class Bind>
Result<std::optional<AlertRecord>> read_alert(const sql::Database& db, std::int64_t mission,
                                              const std::string& where, Bind bind) {
  auto s = sql::Statement::prepare(
      db, scoped(std::string("SELECT ") + kAlertColumns +
                     " FROM alert WHERE mission_id = {mission} AND " + where,
                 mission));
  if (!s) return s.failure();
  bind(s.value());
  return s.value().first_row(alert_of);
}

Result<std::optional<AlertEvent>> read_event(const sql::Database& db, std::int64_t mission,
                                             std::int64_t event_id) {
  auto s =
      sql::Statement::prepare(db, scoped(std::string("SELECT ") + kEventColumns +
                                             " FROM alert_event WHERE id = ?1 AND alert_id IN "
                                             "(SELECT id FROM alert WHERE mission_id = {mission})",
                                         mission));
  if (!s) return s.failure();
  s.value().bind(1, event_id);
  return s.value().first_row(event_of);
}

void bind_key(sql::Statement& s, const AlertKey& key) {
  s.bind(1, key.rule);
  s.bind(2, key.subject);
  s.bind(3, std::int64_t{key.backfill ? 1 : 0});
}

bool same_track(const AlertTrack& a, const AlertTrack& b) {
  return a.breach_streak == b.breach_streak && a.clear_streak == b.clear_streak &&
         a.last_orbit == b.last_orbit;
}

Result<void> write_track(sql::Database& db, std::int64_t mission, const AlertKey& key,
                         const AlertTrack& track) {
  auto s = sql::Statement::prepare(
      db, scoped("INSERT INTO alert_track (mission_id, rule, subject, backfill, breach_streak, "
                 "clear_streak, last_orbit) VALUES ({mission}, ?1, ?2, ?3, ?4, ?5, ?6) "
                 "ON CONFLICT (mission_id, rule, subject, backfill) DO UPDATE SET "
                 "breach_streak = excluded.breach_streak, clear_streak = excluded.clear_streak, "
                 "last_orbit = excluded.last_orbit",
                 mission));
  if (!s) return s.failure();
  bind_key(s.value(), key);
  s.value().bind(4, std::int64_t{track.breach_streak});
  s.value().bind(5, std::int64_t{track.clear_streak});
  bind_orbit(s.value(), 6, track.last_orbit);
  return s.value().run();
}

Result<std::int64_t> insert_alert(sql::Database& db, std::int64_t mission, const AlertKey& key,
                                  const AlertWrite& w, std::optional<std::uint32_t> orbit,
                                  const std::string& at) {
  auto s = sql::Statement::prepare(
      db, scoped("INSERT INTO alert (mission_id, rule, subject, backfill, severity, state, "
                 "opened_at, updated_at, first_orbit, last_orbit, last_value, peak_value, "
                 "limit_value, count, message) VALUES ({mission}, ?1, ?2, ?3, ?4, 'open', ?5, ?5, "
                 "?6, ?6, ?7, ?7, ?8, 1, ?9) RETURNING id",
                 mission));
  if (!s) return s.failure();
  bind_key(s.value(), key);
  s.value().bind(4, std::string(severity_name(w.severity)));
  s.value().bind(5, at);
  bind_orbit(s.value(), 6, orbit);
  s.value().bind(7, w.value);
  s.value().bind(8, w.limit);
  s.value().bind(9, w.message);
  return inserted_id(s.value());
}

Result<void> update_alert(sql::Database& db, std::int64_t id, const AlertWrite& w,
                          std::optional<std::uint32_t> orbit, const std::string& at) {
  using Change = AlertWrite::Change;
  // An escalation asks for a new acknowledgement.
  auto s = sql::Statement::prepare(
      db,
      std::string("UPDATE alert SET updated_at = ?1, last_value = ?2, message = ?3, "
                  "severity = ?4, last_orbit = coalesce(?5, last_orbit), ") +
          (w.change == Change::kClear ? "state = 'cleared', cleared_at = ?1 "
                                      : "peak_value = ?6, count = count + 1 ") +
          (w.change == Change::kEscalate ? ", acked_by = NULL, acked_at = NULL, ack_comment = NULL "
                                         : "") +
          "WHERE id = ?7");
  if (!s) return s.failure();
  s.value().bind(1, at);
  s.value().bind(2, w.value);
  s.value().bind(3, w.message);
  s.value().bind(4, std::string(severity_name(w.severity)));
  bind_orbit(s.value(), 5, orbit);
  s.value().bind(6, w.peak);
  s.value().bind(7, id);
  return s.value().run();
}

Result<void> queue_deliveries(sql::Database& db, std::int64_t alert_id, std::int64_t event_id,
                              const std::vector<std::string>& webhook_urls, double now_unix) {
  auto s = sql::Statement::prepare(db,
                                   "INSERT INTO alert_outbox (event_id, url, idempotency_key, "
                                   "state, created_at, next_attempt_at) "
                                   "VALUES (?1, ?2, ?3, 'pending', ?4, ?4)");
  if (!s) return s.failure();
  // Stable for the event, whatever the number of attempts: receivers drop repeats.
  const std::string idempotency_key =
      "staracc-alert-" + std::to_string(alert_id) + "-event-" + std::to_string(event_id);
  for (const std::string& url : webhook_urls) {
    s.value().bind(1, event_id);
    s.value().bind(2, url);
    s.value().bind(3, idempotency_key);
    s.value().bind(4, now_unix);
    if (auto r = s.value().run(); !r) return r;
  }
  return {};
}

Result<AlertTransition> read_transition(const sql::Database& db, std::int64_t mission,
                                        std::int64_t alert_id, std::int64_t event_id) {
  auto written =
      read_alert(db, mission, "id = ?1", [&](sql::Statement& s) { s.bind(1, alert_id); });
  if (!written) return written.failure();
  auto event = read_event(db, mission, event_id);
  if (!event) return event.failure();
  if (!written.value() || !event.value()) {
    return make_error("alert " + std::to_string(alert_id) + " vanished while being written");
  }
  return AlertTransition{std::move(*written.value()), std::move(*event.value())};
}

// The SQLite evaluation: one IMMEDIATE transaction, so no other connection writes
// between its reads and its writes.
class SqlAlertEvaluation final : public AlertEvaluation {
 public:
  SqlAlertEvaluation(sql::Database& db, std::int64_t mission, std::optional<std::uint32_t> orbit,
                     std::vector<std::string> webhook_urls, double now_unix)
      : db_(db),
        mission_(mission),
        tx_(db),
        orbit_(orbit),
        urls_(std::move(webhook_urls)),
        now_unix_(now_unix) {}

  Result<void> begin() { return tx_.begin(sql::Transaction::kImmediate); }

  Result<TrackedAlert> read(const AlertKey& key) override {
    TrackedAlert out;
    auto s = sql::Statement::prepare(
        db_, scoped("SELECT breach_streak, clear_streak, last_orbit, "
                    "(SELECT start FROM orbit WHERE id = alert_track.last_orbit) FROM alert_track "
                    "WHERE mission_id = {mission} AND rule = ?1 AND subject = ?2 AND backfill = ?3",
                    mission_));
    if (!s) return s.failure();
    bind_key(s.value(), key);
    auto track = s.value().first_row([](const sql::Statement& r) {
      return AlertTrack{static_cast<int>(r.column_int(0)), static_cast<int>(r.column_int(1)),
                        orbit_or_null(r, 2), r.column_optional_double(3)};
    });
    if (!track) return track.failure();
    if (track.value()) out.track = *track.value();
    if (orbit_) {
      // Read once per orbit: an evaluation reads every rule's track of the same orbit.
      if (start_of_ != orbit_) {
        auto start = sql::Statement::prepare(db_, "SELECT start FROM orbit WHERE id = ?1");
        if (!start) return start.failure();
        start.value().bind(1, std::int64_t{*orbit_});
        auto t =
            start.value().first_row([](const sql::Statement& r) { return r.column_double(0); });
        if (!t) return t.failure();
        start_of_ = orbit_;
        orbit_start_ = t.value();
      }
      out.orbit_start = orbit_start_;
    }
    auto open =
        read_alert(db_, mission_, "rule = ?1 AND subject = ?2 AND backfill = ?3 AND state = 'open'",
                   [&](sql::Statement& st) { bind_key(st, key); });
    if (!open) return open.failure();
    out.open = std::move(open.value());
    return out;
  }

  Result<std::optional<AlertTransition>> write(const AlertKey& key, const TrackedAlert& before,
                                               const AlertWrite& w) override {
    // A healthy subject evaluated again writes nothing: the link watch asks every few
    // seconds. An untracked subject reads as the zero track, so one that stays healthy
    // is never written at all.
    if (!same_track(w.track, before.track)) {
      if (auto r = write_track(db_, mission_, key, w.track); !r) return r.failure();
    }
    using Change = AlertWrite::Change;
    if (w.change == Change::kNone) return std::optional<AlertTransition>{};
    if (w.change != Change::kOpen && !before.open) {
      return make_error("alert " + std::string(event_kind_name(event_of_change(w.change))) +
                        " of " + key.rule + " " + key.subject + " with no open alert");
    }
    const std::string at = now_iso();
    std::int64_t alert_id = 0;
    if (w.change == Change::kOpen) {
      auto id = insert_alert(db_, mission_, key, w, orbit_, at);
      if (!id) return id.failure();
      alert_id = id.value();
    } else {
      alert_id = before.open->id;
      if (auto r = update_alert(db_, alert_id, w, orbit_, at); !r) return r.failure();
    }
    auto event_id = insert_event(db_, alert_id, at, event_of_change(w.change), w.severity, orbit_,
                                 w.value, "", w.message);
    if (!event_id) return event_id.failure();
    if (w.notify) {
      if (auto r = queue_deliveries(db_, alert_id, event_id.value(), urls_, now_unix_); !r)
        return r.failure();
    }
    auto transition = read_transition(db_, mission_, alert_id, event_id.value());
    if (!transition) return transition.failure();
    return std::optional<AlertTransition>{std::move(transition.value())};
  }

  Result<void> mark_job_evaluated(std::uint32_t orbit) override {
    auto mark = sql::Statement::prepare(
        db_, scoped("UPDATE job SET evaluated = 1 WHERE mission_id = {mission} AND orbit_id = ?1",
                    mission_));
    if (!mark) return mark.failure();
    mark.value().bind(1, std::int64_t{orbit});
    return mark.value().run();
  }

  void set_orbit(std::optional<std::uint32_t> orbit) override { orbit_ = orbit; }

  Result<void> commit() override { return tx_.commit(); }

 private:
  sql::Database& db_;
  std::int64_t mission_;
  sql::Transaction tx_;
  std::optional<std::uint32_t> orbit_;
  std::optional<std::uint32_t> start_of_;  // the orbit whose start orbit_start_ holds
  std::optional<double> orbit_start_;
  std::vector<std::string> urls_;
  double now_unix_;
};

}  // namespace

Result<void> SqlAlerts::save_link_window(const std::string& link,
                                         const telemetry::LinkCounters& counters, double now_unix) {
  auto s = sql::Statement::prepare(
      db_,
      "INSERT INTO link_window (link, counters, updated_at) VALUES (?1, ?2, ?3) "
      "ON CONFLICT (link) DO UPDATE SET counters = excluded.counters, "
      "updated_at = excluded.updated_at");
  if (!s) return s.failure();
  s.value().bind(1, link);
  s.value().bind(2, link::counters_json(counters).dump());
  s.value().bind(3, now_unix);
  return s.value().run();
}

// A window's text that does not parse (a damaged row) reads as an empty window: the
// link rules start it again rather than stop.
Result<std::map<std::string, telemetry::LinkCounters>> SqlAlerts::link_windows() const {
  auto rows = all_rows<std::pair<std::string, telemetry::LinkCounters>>(
      db_, "SELECT link, counters FROM link_window", [](const sql::Statement& s) {
        return std::pair{s.column_text(0), link::counters_from_json(nlohmann::json::parse(
                                               s.column_text(1), nullptr, false))};
      });
  if (!rows) return rows.failure();
  return std::map<std::string, telemetry::LinkCounters>(rows.value().begin(), rows.value().end());
}

Result<std::unique_ptr<AlertEvaluation>> SqlAlerts::begin_evaluation(
    std::optional<std::uint32_t> orbit, const std::vector<std::string>& webhook_urls,
    double now_unix) {
  auto evaluation =
      std::make_unique<SqlAlertEvaluation>(db_, mission_, orbit, webhook_urls, now_unix);
  if (auto r = evaluation->begin(); !r) return r.failure();
  return std::unique_ptr<AlertEvaluation>(std::move(evaluation));
}

Result<std::vector<AlertRecord>> SqlAlerts::list(const AlertFilter& f) const {
  // Only open, acknowledged and shelved read the clock (?4).
  std::string state = "1 = 1";
  switch (f.view) {
    case AlertView::kAll:
      break;
    case AlertView::kActive:
      state = "state = 'open'";
      break;
    case AlertView::kOpen:
      state = "state = 'open' AND acked_at IS NULL AND coalesce(shelved_until, 0) <= ?4";
      break;
    case AlertView::kAcknowledged:
      state = "state = 'open' AND acked_at IS NOT NULL AND coalesce(shelved_until, 0) <= ?4";
      break;
    case AlertView::kShelved:
      state = "state = 'open' AND shelved_until > ?4";
      break;
    case AlertView::kCleared:
      state = "state = 'cleared'";
      break;
  }
  // An alert's orbits run from first_orbit to last_orbit (first alone when it has no
  // last), in on-board time: an orbit is among them when its start lies between theirs,
  // and an on-board time range matches when it overlaps their span.
  const char* orbits =
      " AND (?7 IS NULL OR EXISTS (SELECT 1 FROM orbit x, orbit f, orbit l WHERE x.id = ?7 AND"
      " f.id = alert.first_orbit AND l.id = coalesce(alert.last_orbit, alert.first_orbit) AND"
      " x.start >= f.start AND x.start <= l.start))"
      " AND ((?8 IS NULL AND ?9 IS NULL) OR EXISTS (SELECT 1 FROM orbit f, orbit l WHERE"
      " f.id = alert.first_orbit AND l.id = coalesce(alert.last_orbit, alert.first_orbit)"
      " AND (?9 IS NULL OR f.start < ?9) AND (?8 IS NULL OR coalesce(l.\"end\", l.start) >= ?8)))";
  return all_rows<AlertRecord>(
      db_,
      scoped(std::string("SELECT ") + kAlertColumns +
                 " FROM alert WHERE mission_id = {mission} AND (?1 = '' OR severity = ?1) "
                 "AND (?2 = '' OR updated_at >= ?2) "
                 "AND (?3 IS NULL OR id < ?3) AND (?5 = '' OR rule = ?5) "
                 "AND (?6 = '' OR subject = ?6 OR substr(subject, 1, length(?6) + 1) = ?6 || ' ') "
                 "AND " +
                 state + orbits + " ORDER BY id DESC LIMIT " + std::to_string(f.limit),
             mission_),
      alert_of, [&](sql::Statement& st) {
        st.bind(1, f.severity ? std::string(severity_name(*f.severity)) : std::string());
        st.bind(2, f.since);
        st.bind(3, f.before_id);
        st.bind(4, f.now_unix);
        st.bind(5, f.rule);
        st.bind(6, f.unit);
        st.bind(7, f.orbit ? std::optional<std::int64_t>(*f.orbit) : std::nullopt);
        st.bind(8, f.onboard_from);
        st.bind(9, f.onboard_to);
      });
}

Result<std::optional<AlertRecord>> SqlAlerts::find(std::int64_t id) const {
  return read_alert(db_, mission_, "id = ?1", [&](sql::Statement& s) { s.bind(1, id); });
}

Result<std::vector<AlertEvent>> SqlAlerts::events(std::int64_t alert_id) const {
  return all_rows<AlertEvent>(
      db_,
      scoped(std::string("SELECT ") + kEventColumns +
                 " FROM alert_event WHERE alert_id = ?1 AND alert_id IN "
                 "(SELECT id FROM alert WHERE mission_id = {mission}) ORDER BY id",
             mission_),
      event_of, [&](sql::Statement& s) { s.bind(1, alert_id); });
}

Result<std::optional<AlertEvent>> SqlAlerts::event(std::int64_t event_id) const {
  return read_event(db_, mission_, event_id);
}

// An operator's action on an open alert, in one IMMEDIATE transaction: `act` writes it
// and its event. Returns the alert after it; nothing when there is no such alert; the
// alert unchanged when it has cleared (there is nothing to act on).
template <class Act>
Result<std::optional<AlertRecord>> SqlAlerts::on_open_alert(std::int64_t id, Act act) {
  sql::Transaction tx(db_);
  if (auto r = tx.begin(sql::Transaction::kImmediate); !r) return r.failure();
  const auto found = find(id);
  if (!found) return found.failure();
  if (!found.value() || found.value()->state != AlertState::kOpen) return found.value();
  if (auto r = act(*found.value()); !r) return r.failure();
  if (auto r = tx.commit(); !r) return r.failure();
  return find(id);
}

Result<std::optional<AlertRecord>> SqlAlerts::ack(std::int64_t id, const std::string& by,
                                                  const std::string& comment) {
  return on_open_alert(id, [&](const AlertRecord& a) -> Result<void> {
    const std::string at = now_iso();
    auto s = sql::Statement::prepare(
        db_,
        "UPDATE alert SET acked_by = ?1, acked_at = ?2, ack_comment = nullif(?3, '') "
        "WHERE id = ?4");
    if (!s) return s.failure();
    s.value().bind(1, by);
    s.value().bind(2, at);
    s.value().bind(3, comment);
    s.value().bind(4, id);
    if (auto r = s.value().run(); !r) return r;
    if (auto e = insert_event(db_, id, at, AlertEventKind::kAck, a.severity, std::nullopt,
                              std::nullopt, by, comment);
        !e) {
      return e.failure();
    }
    return {};
  });
}

Result<std::optional<AlertRecord>> SqlAlerts::shelve(std::int64_t id, const std::string& by,
                                                     double until_unix, const std::string& comment,
                                                     double now_unix) {
  return on_open_alert(id, [&](const AlertRecord& a) -> Result<void> {
    const bool unshelve = until_unix <= now_unix;
    auto s =
        sql::Statement::prepare(db_,
                                "UPDATE alert SET shelved_until = ?1, shelved_by = nullif(?2, ''), "
                                "shelve_comment = nullif(?3, '') WHERE id = ?4");
    if (!s) return s.failure();
    if (unshelve) {
      s.value().bind_null(1);
    } else {
      s.value().bind(1, until_unix);
    }
    s.value().bind(2, unshelve ? std::string() : by);
    s.value().bind(3, unshelve ? std::string() : comment);
    s.value().bind(4, id);
    if (auto r = s.value().run(); !r) return r;
    const std::string note =
        unshelve ? comment
                 : "until " + format_iso8601(until_unix) + (comment.empty() ? "" : ": " + comment);
    if (auto e = insert_event(db_, id, now_iso(),
                              unshelve ? AlertEventKind::kUnshelve : AlertEventKind::kShelve,
                              a.severity, std::nullopt, std::nullopt, by, note);
        !e) {
      return e.failure();
    }
    return {};
  });
}

Result<std::map<Severity, std::int64_t>> SqlAlerts::open_counts() const {
  return counts_of(db_,
                   scoped("SELECT severity, count(*) FROM alert WHERE mission_id = {mission} AND "
                          "state = 'open' GROUP BY severity",
                          mission_),
                   parse_severity);
}

}  // namespace staracc::store
