// The alerts repository on SQLite: tracks, alerts, their events, and the outbox rows
// an evaluation writes, each evaluation in one transaction (docs/alerts.md).

#include "sqlite_store.hpp"

namespace staracc::store {
namespace {

constexpr const char* kAlertColumns =
    "id, rule, subject, backfill, severity, state, opened_at, updated_at, cleared_at, first_orbit, "
    "last_orbit, last_value, peak_value, limit_value, count, message, acked_by, acked_at, "
    "ack_comment, "
    "shelved_until, shelved_by, shelve_comment";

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
  a.severity = s.column_text(4);
  a.state = s.column_text(5);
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
  if (!s.column_is_null(19)) a.shelved_until = s.column_double(19);
  a.shelved_by = s.column_text(20);
  a.shelve_comment = s.column_text(21);
  return a;
}

constexpr const char* kEventColumns =
    "id, alert_id, at, kind, severity, orbit, value, actor, comment";

AlertEvent event_of(const sql::Statement& s) {
  AlertEvent e;
  e.id = s.column_int(0);
  e.alert_id = s.column_int(1);
  e.at = s.column_text(2);
  e.kind = s.column_text(3);
  e.severity = s.column_text(4);
  e.orbit = orbit_or_null(s, 5);
  if (!s.column_is_null(6)) e.value = s.column_double(6);
  e.actor = s.column_text(7);
  e.comment = s.column_text(8);
  return e;
}

void bind_orbit(sql::Statement& s, int i, std::optional<std::uint32_t> orbit) {
  orbit ? s.bind(i, std::int64_t{*orbit}) : s.bind_null(i);
}

const char* change_name(AlertStep::Change c) {
  switch (c) {
    case AlertStep::Change::kOpen:
      return "open";
    case AlertStep::Change::kUpdate:
      return "update";
    case AlertStep::Change::kEscalate:
      return "escalate";
    case AlertStep::Change::kClear:
      return "clear";
    case AlertStep::Change::kNone:
      break;
  }
  return "none";
}

Result<std::int64_t> insert_event(sql::Database& db, std::int64_t alert_id, const std::string& at,
                                  const char* kind, const std::string& severity,
                                  std::optional<std::uint32_t> orbit, std::optional<double> value,
                                  const std::string& actor, const std::string& comment) {
  auto s = sql::Statement::prepare(
      db,
      "INSERT INTO alert_event (alert_id, at, kind, severity, orbit, value, actor, comment) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, nullif(?7, ''), nullif(?8, ''))");
  if (!s) return Error{s.error()};
  s.value().bind(1, alert_id);
  s.value().bind(2, at);
  s.value().bind(3, std::string(kind));
  s.value().bind(4, severity);
  bind_orbit(s.value(), 5, orbit);
  s.value().bind(6, value);
  s.value().bind(7, actor);
  s.value().bind(8, comment);
  if (auto r = s.value().run(); !r) return Error{r.error()};
  return db.last_insert_rowid();
}

template <class Bind>
Result<std::optional<AlertRecord>> read_alert(const sql::Database& db, const std::string& where,
                                              Bind bind) {
  auto s = sql::Statement::prepare(
      db, std::string("SELECT ") + kAlertColumns + " FROM alert WHERE " + where);
  if (!s) return Error{s.error()};
  bind(s.value());
  return s.value().first_row(alert_of);
}

Result<std::optional<AlertEvent>> read_event(const sql::Database& db, std::int64_t event_id) {
  auto s = sql::Statement::prepare(
      db, std::string("SELECT ") + kEventColumns + " FROM alert_event WHERE id = ?1");
  if (!s) return Error{s.error()};
  s.value().bind(1, event_id);
  return s.value().first_row(event_of);
}

// One step inside the caller's transaction: the track, the alert, its event, its
// outbox rows.
Result<std::optional<AlertTransition>> apply_step(sql::Database& db, const AlertRequest& request,
                                                  std::optional<std::uint32_t> orbit,
                                                  const std::vector<std::string>& webhook_urls,
                                                  double now_unix) {
  const AlertKey& key = request.key;
  auto bind_key = [&](sql::Statement& s) {
    s.bind(1, key.rule);
    s.bind(2, key.subject);
    s.bind(3, std::int64_t{key.backfill ? 1 : 0});
  };
  AlertTrack track;
  bool tracked = false;
  {
    auto s =
        sql::Statement::prepare(db,
                                "SELECT breach_streak, clear_streak, last_orbit FROM alert_track "
                                "WHERE rule = ?1 AND subject = ?2 AND backfill = ?3");
    if (!s) return Error{s.error()};
    bind_key(s.value());
    auto row = s.value().first_row([](const sql::Statement& r) {
      return AlertTrack{static_cast<int>(r.column_int(0)), static_cast<int>(r.column_int(1)),
                        orbit_or_null(r, 2)};
    });
    if (!row) return Error{row.error()};
    if (row.value()) {
      tracked = true;
      track = *row.value();
    }
  }
  const auto open_row =
      read_alert(db, "rule = ?1 AND subject = ?2 AND backfill = ?3 AND state = 'open'", bind_key);
  if (!open_row) return Error{open_row.error()};
  const std::optional<AlertRecord>& open = open_row.value();
  const AlertStep step = request.decide(track, open ? &*open : nullptr);
  // A healthy subject evaluated again writes nothing: the link watch asks every few
  // seconds.
  const bool same = tracked && step.track.breach_streak == track.breach_streak &&
                    step.track.clear_streak == track.clear_streak &&
                    step.track.last_orbit == track.last_orbit;
  const bool untouched_new = !tracked && step.track.breach_streak == 0 &&
                             step.track.clear_streak == 0 && !step.track.last_orbit;
  if (!same && !untouched_new) {
    auto s = sql::Statement::prepare(
        db,
        "INSERT INTO alert_track (rule, subject, backfill, breach_streak, clear_streak, "
        "last_orbit) "
        "VALUES (?1, ?2, ?3, ?4, ?5, ?6) ON CONFLICT (rule, subject, backfill) DO UPDATE SET "
        "breach_streak = excluded.breach_streak, clear_streak = excluded.clear_streak, "
        "last_orbit = excluded.last_orbit");
    if (!s) return Error{s.error()};
    bind_key(s.value());
    s.value().bind(4, std::int64_t{step.track.breach_streak});
    s.value().bind(5, std::int64_t{step.track.clear_streak});
    bind_orbit(s.value(), 6, step.track.last_orbit);
    if (auto r = s.value().run(); !r) return Error{r.error()};
  }
  using Change = AlertStep::Change;
  if (step.change == Change::kNone) return std::optional<AlertTransition>{};
  if (step.change != Change::kOpen && !open)
    return make_error("alert step '" + std::string(change_name(step.change)) + "' of " + key.rule +
                      " " + key.subject + " with no open alert");
  const std::string at = now_iso();
  std::int64_t alert_id = 0;
  if (step.change == Change::kOpen) {
    auto s = sql::Statement::prepare(
        db,
        "INSERT INTO alert (rule, subject, backfill, severity, state, opened_at, updated_at, "
        "first_orbit, "
        "last_orbit, last_value, peak_value, limit_value, count, message) "
        "VALUES (?1, ?2, ?3, ?4, 'open', ?5, ?5, ?6, ?6, ?7, ?7, ?8, 1, ?9)");
    if (!s) return Error{s.error()};
    bind_key(s.value());
    s.value().bind(4, step.severity);
    s.value().bind(5, at);
    bind_orbit(s.value(), 6, orbit);
    s.value().bind(7, step.value);
    s.value().bind(8, step.limit);
    s.value().bind(9, step.message);
    if (auto r = s.value().run(); !r) return Error{r.error()};
    alert_id = db.last_insert_rowid();
  } else {
    alert_id = open->id;
    const bool clear = step.change == Change::kClear;
    auto s = sql::Statement::prepare(
        db, std::string(
                "UPDATE alert SET updated_at = ?1, last_value = ?2, message = ?3, severity = ?4, "
                "last_orbit = coalesce(?5, last_orbit), ") +
                (clear ? "state = 'cleared', cleared_at = ?1 "
                       : "peak_value = ?6, count = count + 1 ") +
                (step.change == Change::kEscalate
                     ? ", acked_by = NULL, acked_at = NULL, ack_comment = NULL "
                     : "") +
                "WHERE id = ?7");
    if (!s) return Error{s.error()};
    s.value().bind(1, at);
    s.value().bind(2, step.value);
    s.value().bind(3, step.message);
    s.value().bind(4, step.severity);
    bind_orbit(s.value(), 5, orbit);
    s.value().bind(6, step.peak);
    s.value().bind(7, alert_id);
    if (auto r = s.value().run(); !r) return Error{r.error()};
  }
  auto event_id = insert_event(db, alert_id, at, change_name(step.change), step.severity, orbit,
                               step.value, "", step.message);
  if (!event_id) return Error{event_id.error()};
  if (step.notify) {
    auto s = sql::Statement::prepare(db,
                                     "INSERT INTO alert_outbox (event_id, url, idempotency_key, "
                                     "state, created_at, next_attempt_at) "
                                     "VALUES (?1, ?2, ?3, 'pending', ?4, ?4)");
    if (!s) return Error{s.error()};
    // Stable for the event, whatever the number of attempts: receivers drop repeats.
    const std::string idempotency_key =
        "staracc-alert-" + std::to_string(alert_id) + "-event-" + std::to_string(event_id.value());
    for (const std::string& url : webhook_urls) {
      s.value().bind(1, event_id.value());
      s.value().bind(2, url);
      s.value().bind(3, idempotency_key);
      s.value().bind(4, now_unix);
      if (auto r = s.value().run(); !r) return Error{r.error()};
    }
  }
  AlertTransition out;
  auto written = read_alert(db, "id = ?1", [&](sql::Statement& s) { s.bind(1, alert_id); });
  if (!written) return Error{written.error()};
  auto event = read_event(db, event_id.value());
  if (!event) return Error{event.error()};
  if (!written.value() || !event.value()) {
    return make_error("alert " + std::to_string(alert_id) + " vanished while being written");
  }
  out.alert = std::move(*written.value());
  out.event = std::move(*event.value());
  return std::optional<AlertTransition>{std::move(out)};
}

}  // namespace

Result<void> SqliteAlerts::save_link_window(const std::string& link,
                                            const std::string& counters_json, double now_unix) {
  auto s = sql::Statement::prepare(
      db_,
      "INSERT INTO link_window (link, counters, updated_at) VALUES (?1, ?2, ?3) "
      "ON CONFLICT (link) DO UPDATE SET counters = excluded.counters, "
      "updated_at = excluded.updated_at");
  if (!s) return Error{s.error()};
  s.value().bind(1, link);
  s.value().bind(2, counters_json);
  s.value().bind(3, now_unix);
  return s.value().run();
}

Result<std::map<std::string, std::string>> SqliteAlerts::link_windows() const {
  auto rows = all_rows<std::pair<std::string, std::string>>(
      db_, "SELECT link, counters FROM link_window", [](const sql::Statement& s) {
        return std::pair{s.column_text(0), s.column_text(1)};
      });
  if (!rows) return Error{rows.error()};
  return std::map<std::string, std::string>(rows.value().begin(), rows.value().end());
}

Result<std::vector<AlertTransition>> SqliteAlerts::step(
    const std::vector<AlertRequest>& requests, std::optional<std::uint32_t> orbit,
    const std::vector<std::string>& webhook_urls, double now_unix,
    std::optional<std::uint32_t> evaluated_job) {
  sql::Database& db = db_;
  sql::Transaction tx(db);
  if (auto r = tx.begin(sql::Transaction::kImmediate); !r) return Error{r.error()};
  std::vector<AlertTransition> out;
  for (const AlertRequest& request : requests) {
    auto r = apply_step(db, request, orbit, webhook_urls, now_unix);
    if (!r) return Error{r.error()};
    if (r.value()) out.push_back(std::move(*r.value()));
  }
  if (evaluated_job) {
    auto mark = sql::Statement::prepare(db, "UPDATE job SET evaluated = 1 WHERE orbit = ?1");
    if (!mark) return Error{mark.error()};
    mark.value().bind(1, std::int64_t{*evaluated_job});
    if (auto r = mark.value().run(); !r) return Error{r.error()};
  }
  if (auto r = tx.commit(); !r) return Error{r.error()};
  return out;
}

Result<std::vector<AlertRecord>> SqliteAlerts::list(const AlertFilter& f) const {
  // acknowledged: open and acked; shelved: open and shelved now (whether acked or not);
  // open: open, neither acknowledged nor shelved. Only those three read the clock (?4).
  std::string state = "1";
  if (f.state == "cleared") state = "state = 'cleared'";
  if (f.state == "open")
    state = "state = 'open' AND acked_at IS NULL AND coalesce(shelved_until, 0) <= ?4";
  if (f.state == "acknowledged")
    state = "state = 'open' AND acked_at IS NOT NULL AND coalesce(shelved_until, 0) <= ?4";
  if (f.state == "shelved") state = "state = 'open' AND shelved_until > ?4";
  if (f.state == "active") state = "state = 'open'";
  const bool reads_clock = state.find("?4") != std::string::npos;
  return all_rows<AlertRecord>(
      db_,
      std::string("SELECT ") + kAlertColumns +
          " FROM alert WHERE (?1 = '' OR severity = ?1) AND (?2 = '' OR updated_at >= ?2) "
          "AND (?3 IS NULL OR id < ?3) AND " +
          state + " ORDER BY id DESC LIMIT " + std::to_string(f.limit),
      alert_of, [&](sql::Statement& st) {
        st.bind(1, f.severity);
        st.bind(2, f.since);
        f.before_id ? st.bind(3, *f.before_id) : st.bind_null(3);
        if (reads_clock) st.bind(4, f.now_unix);
      });
}

Result<std::optional<AlertRecord>> SqliteAlerts::find(std::int64_t id) const {
  return read_alert(db_, "id = ?1", [&](sql::Statement& s) { s.bind(1, id); });
}

Result<std::vector<AlertEvent>> SqliteAlerts::events(std::int64_t alert_id) const {
  return all_rows<AlertEvent>(
      db_,
      std::string("SELECT ") + kEventColumns + " FROM alert_event WHERE alert_id = ?1 ORDER BY id",
      event_of, [&](sql::Statement& s) { s.bind(1, alert_id); });
}

Result<std::optional<AlertEvent>> SqliteAlerts::event(std::int64_t event_id) const {
  return read_event(db_, event_id);
}

// An operator's action on an open alert, in one IMMEDIATE transaction: `act` writes it
// and its event. Returns the alert after it; nothing when there is no such alert; the
// alert unchanged when it has cleared (there is nothing to act on).
template <class Act>
Result<std::optional<AlertRecord>> SqliteAlerts::on_open_alert(std::int64_t id, Act act) {
  sql::Transaction tx(db_);
  if (auto r = tx.begin(sql::Transaction::kImmediate); !r) return Error{r.error()};
  const auto found = find(id);
  if (!found) return Error{found.error()};
  if (!found.value() || found.value()->state != "open") return found.value();
  if (auto r = act(*found.value()); !r) return Error{r.error()};
  if (auto r = tx.commit(); !r) return Error{r.error()};
  return find(id);
}

Result<std::optional<AlertRecord>> SqliteAlerts::ack(std::int64_t id, const std::string& by,
                                                     const std::string& comment) {
  return on_open_alert(id, [&](const AlertRecord& a) -> Result<void> {
    const std::string at = now_iso();
    auto s = sql::Statement::prepare(
        db_,
        "UPDATE alert SET acked_by = ?1, acked_at = ?2, ack_comment = nullif(?3, '') "
        "WHERE id = ?4");
    if (!s) return Error{s.error()};
    s.value().bind(1, by);
    s.value().bind(2, at);
    s.value().bind(3, comment);
    s.value().bind(4, id);
    if (auto r = s.value().run(); !r) return r;
    if (auto e =
            insert_event(db_, id, at, "ack", a.severity, std::nullopt, std::nullopt, by, comment);
        !e) {
      return Error{e.error()};
    }
    return {};
  });
}

Result<std::optional<AlertRecord>> SqliteAlerts::shelve(std::int64_t id, const std::string& by,
                                                        double until_unix,
                                                        const std::string& comment,
                                                        double now_unix) {
  return on_open_alert(id, [&](const AlertRecord& a) -> Result<void> {
    const bool unshelve = until_unix <= now_unix;
    auto s =
        sql::Statement::prepare(db_,
                                "UPDATE alert SET shelved_until = ?1, shelved_by = nullif(?2, ''), "
                                "shelve_comment = nullif(?3, '') WHERE id = ?4");
    if (!s) return Error{s.error()};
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
    if (auto e = insert_event(db_, id, now_iso(), unshelve ? "unshelve" : "shelve", a.severity,
                              std::nullopt, std::nullopt, by, note);
        !e) {
      return Error{e.error()};
    }
    return {};
  });
}

Result<std::map<std::string, std::int64_t>> SqliteAlerts::open_counts() const {
  return counts_of(db_,
                   "SELECT severity, count(*) FROM alert WHERE state = 'open' GROUP BY severity");
}

}  // namespace staracc::store
