// Alerts, their history and the webhook outbox, in the store (docs/alerts.md).

#include "sqlite.hpp"
#include "store_impl.hpp"

namespace staracc::store {
namespace {

constexpr const char* kAlertColumns =
    "id, rule, subject, backfill, severity, state, opened_at, updated_at, cleared_at, first_orbit, "
    "last_orbit, last_value, peak_value, limit_value, count, message, acked_by, acked_at, ack_comment, "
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

constexpr const char* kEventColumns = "id, alert_id, at, kind, severity, orbit, value, actor, comment";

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
  d.state = s.column_text(5);
  d.attempts = static_cast<int>(s.column_int(6));
  d.created_at = s.column_double(7);
  d.next_attempt_at = s.column_double(8);
  d.last_error = s.column_text(9);
  d.delivered_at = s.column_text(10);
  d.event_kind = s.column_text(11);
  return d;
}

template <typename T, typename Of>
std::vector<T> all_rows(const sql::Database& db, const std::string& text, Of of,
                        const std::function<void(sql::Statement&)>& bind = {}) {
  std::vector<T> out;
  auto s = sql::Statement::prepare(db, text);
  if (!s) return out;
  if (bind) bind(s.value());
  while (true) {
    auto row = s.value().step();
    if (!row || !row.value()) break;
    out.push_back(of(s.value()));
  }
  return out;
}

// "SELECT key, count(*) ... GROUP BY key" as a map.
std::map<std::string, std::int64_t> counts_of(const sql::Database& db, const std::string& text) {
  std::map<std::string, std::int64_t> out;
  for (const auto& [k, n] : all_rows<std::pair<std::string, std::int64_t>>(
           db, text, [](const sql::Statement& s) { return std::pair{s.column_text(0), s.column_int(1)}; })) {
    out[k] = n;
  }
  return out;
}

void bind_orbit(sql::Statement& s, int i, std::optional<std::uint32_t> orbit) {
  orbit ? s.bind(i, std::int64_t{*orbit}) : s.bind_null(i);
}

const char* change_name(AlertStep::Change c) {
  switch (c) {
    case AlertStep::Change::kOpen: return "open";
    case AlertStep::Change::kUpdate: return "update";
    case AlertStep::Change::kEscalate: return "escalate";
    case AlertStep::Change::kClear: return "clear";
    case AlertStep::Change::kNone: break;
  }
  return "none";
}

Result<std::int64_t> insert_event(sql::Database& db, std::int64_t alert_id, const std::string& at, const char* kind,
                                  const std::string& severity, std::optional<std::uint32_t> orbit,
                                  std::optional<double> value, const std::string& actor, const std::string& comment) {
  auto s = sql::Statement::prepare(
      db, "INSERT INTO alert_event (alert_id, at, kind, severity, orbit, value, actor, comment) "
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
  if (auto r = run_once(s.value()); !r) return Error{r.error()};
  return db.last_insert_rowid();
}

std::optional<AlertRecord> read_alert(const sql::Database& db, const std::string& where,
                                      const std::function<void(sql::Statement&)>& bind) {
  auto rows = all_rows<AlertRecord>(db, std::string("SELECT ") + kAlertColumns + " FROM alert WHERE " + where,
                                    alert_of, bind);
  if (rows.empty()) return std::nullopt;
  return rows.front();
}

std::optional<AlertEvent> read_event(const sql::Database& db, std::int64_t event_id) {
  auto rows = all_rows<AlertEvent>(db, std::string("SELECT ") + kEventColumns + " FROM alert_event WHERE id = ?1",
                                   event_of, [&](sql::Statement& s) { s.bind(1, event_id); });
  if (rows.empty()) return std::nullopt;
  return rows.front();
}

// One step inside the caller's transaction: the track, the alert, its event, its
// outbox rows.
Result<std::optional<AlertTransition>> apply_step(sql::Database& db, const AlertRequest& request,
                                                  std::optional<std::uint32_t> orbit,
                                                  const std::vector<std::string>& webhook_urls, double now_unix) {
  const AlertKey& key = request.key;
  auto bind_key = [&](sql::Statement& s) {
    s.bind(1, key.rule);
    s.bind(2, key.subject);
    s.bind(3, std::int64_t{key.backfill ? 1 : 0});
  };
  AlertTrack track;
  bool tracked = false;
  {
    auto s = sql::Statement::prepare(db, "SELECT breach_streak, clear_streak, last_orbit FROM alert_track "
                                         "WHERE rule = ?1 AND subject = ?2 AND backfill = ?3");
    if (!s) return Error{s.error()};
    bind_key(s.value());
    auto row = s.value().step();
    if (!row) return Error{row.error()};
    if (row.value()) {
      tracked = true;
      track.breach_streak = static_cast<int>(s.value().column_int(0));
      track.clear_streak = static_cast<int>(s.value().column_int(1));
      track.last_orbit = orbit_or_null(s.value(), 2);
    }
  }
  const auto open = read_alert(db, "rule = ?1 AND subject = ?2 AND backfill = ?3 AND state = 'open'", bind_key);
  const AlertStep step = request.decide(track, open ? &*open : nullptr);
  // A healthy subject evaluated again writes nothing: the link watch asks every few
  // seconds.
  const bool same = tracked && step.track.breach_streak == track.breach_streak &&
                    step.track.clear_streak == track.clear_streak && step.track.last_orbit == track.last_orbit;
  const bool untouched_new = !tracked && step.track.breach_streak == 0 && step.track.clear_streak == 0 &&
                             !step.track.last_orbit;
  if (!same && !untouched_new) {
    auto s = sql::Statement::prepare(
        db, "INSERT INTO alert_track (rule, subject, backfill, breach_streak, clear_streak, last_orbit) "
            "VALUES (?1, ?2, ?3, ?4, ?5, ?6) ON CONFLICT (rule, subject, backfill) DO UPDATE SET "
            "breach_streak = excluded.breach_streak, clear_streak = excluded.clear_streak, "
            "last_orbit = excluded.last_orbit");
    if (!s) return Error{s.error()};
    bind_key(s.value());
    s.value().bind(4, std::int64_t{step.track.breach_streak});
    s.value().bind(5, std::int64_t{step.track.clear_streak});
    bind_orbit(s.value(), 6, step.track.last_orbit);
    if (auto r = run_once(s.value()); !r) return Error{r.error()};
  }
  using Change = AlertStep::Change;
  if (step.change == Change::kNone) return std::optional<AlertTransition>{};
  if (step.change != Change::kOpen && !open) return make_error("alert step '" + std::string(change_name(step.change)) +
                                                                 "' of " + key.rule + " " + key.subject + " with no open alert");
  const std::string at = now_iso();
  std::int64_t alert_id = 0;
  if (step.change == Change::kOpen) {
    auto s = sql::Statement::prepare(
        db, "INSERT INTO alert (rule, subject, backfill, severity, state, opened_at, updated_at, first_orbit, "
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
    if (auto r = run_once(s.value()); !r) return Error{r.error()};
    alert_id = db.last_insert_rowid();
  } else {
    alert_id = open->id;
    const bool clear = step.change == Change::kClear;
    auto s = sql::Statement::prepare(
        db, std::string("UPDATE alert SET updated_at = ?1, last_value = ?2, message = ?3, severity = ?4, "
                        "last_orbit = coalesce(?5, last_orbit), ") +
                (clear ? "state = 'cleared', cleared_at = ?1 "
                       : "peak_value = ?6, count = count + 1 ") +
                (step.change == Change::kEscalate ? ", acked_by = NULL, acked_at = NULL, ack_comment = NULL " : "") +
                "WHERE id = ?7");
    if (!s) return Error{s.error()};
    s.value().bind(1, at);
    s.value().bind(2, step.value);
    s.value().bind(3, step.message);
    s.value().bind(4, step.severity);
    bind_orbit(s.value(), 5, orbit);
    s.value().bind(6, step.peak);
    s.value().bind(7, alert_id);
    if (auto r = run_once(s.value()); !r) return Error{r.error()};
  }
  auto event_id = insert_event(db, alert_id, at, change_name(step.change), step.severity, orbit, step.value, "",
                               step.message);
  if (!event_id) return Error{event_id.error()};
  if (step.notify) {
    auto s = sql::Statement::prepare(
        db, "INSERT INTO alert_outbox (event_id, url, idempotency_key, state, created_at, next_attempt_at) "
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
      if (auto r = run_once(s.value()); !r) return Error{r.error()};
    }
  }
  AlertTransition out;
  auto written = read_alert(db, "id = ?1", [&](sql::Statement& s) { s.bind(1, alert_id); });
  auto event = read_event(db, event_id.value());
  if (!written || !event) return make_error("alert " + std::to_string(alert_id) + " vanished while being written");
  out.alert = std::move(*written);
  out.event = std::move(*event);
  return std::optional<AlertTransition>{std::move(out)};
}

}  // namespace

Result<bool> Store::save_link_window(const std::string& link, const std::string& counters_json, double now_unix) {
  auto s = sql::Statement::prepare(impl_->db,
                                   "INSERT INTO link_window (link, counters, updated_at) VALUES (?1, ?2, ?3) "
                                   "ON CONFLICT (link) DO UPDATE SET counters = excluded.counters, "
                                   "updated_at = excluded.updated_at");
  if (!s) return Error{s.error()};
  s.value().bind(1, link);
  s.value().bind(2, counters_json);
  s.value().bind(3, now_unix);
  return run_once(s.value());
}

Result<std::map<std::string, std::string>> Store::link_windows() const {
  auto s = sql::Statement::prepare(impl_->db, "SELECT link, counters FROM link_window");
  if (!s) return Error{s.error()};
  std::map<std::string, std::string> out;
  while (true) {
    auto row = s.value().step();
    if (!row) return Error{row.error()};
    if (!row.value()) return out;
    out[s.value().column_text(0)] = s.value().column_text(1);
  }
}

Result<std::vector<AlertTransition>> Store::step_alerts(const std::vector<AlertRequest>& requests,
                                                        std::optional<std::uint32_t> orbit,
                                                        const std::vector<std::string>& webhook_urls,
                                                        double now_unix,
                                                        std::optional<std::uint32_t> evaluated_job) {
  sql::Database& db = impl_->db;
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
    if (auto r = run_once(mark.value()); !r) return Error{r.error()};
  }
  if (auto r = tx.commit(); !r) return Error{r.error()};
  return out;
}

std::vector<AlertRecord> Store::alerts(const AlertFilter& f) const {
  // acknowledged: open and acked; shelved: open and shelved now (whether acked or not);
  // open: open, neither acknowledged nor shelved.
  std::string where = "1";
  if (f.state == "cleared") where += " AND state = 'cleared'";
  if (f.state == "open") where += " AND state = 'open' AND acked_at IS NULL AND coalesce(shelved_until, 0) <= ?4";
  if (f.state == "acknowledged") where += " AND state = 'open' AND acked_at IS NOT NULL AND coalesce(shelved_until, 0) <= ?4";
  if (f.state == "shelved") where += " AND state = 'open' AND shelved_until > ?4";
  if (f.state == "active") where += " AND state = 'open'";
  if (!f.severity.empty()) where += " AND severity = ?1";
  if (!f.since.empty()) where += " AND updated_at >= ?2";
  if (f.before_id) where += " AND id < ?3";
  return all_rows<AlertRecord>(
      impl_->db, std::string("SELECT ") + kAlertColumns + " FROM alert WHERE " + where + " ORDER BY id DESC LIMIT " +
                     std::to_string(f.limit),
      alert_of, [&](sql::Statement& s) {
        s.bind(1, f.severity);
        s.bind(2, f.since);
        s.bind(3, f.before_id.value_or(0));
        s.bind(4, f.now_unix);
      });
}

std::optional<AlertRecord> Store::alert(std::int64_t id) const {
  return read_alert(impl_->db, "id = ?1", [&](sql::Statement& s) { s.bind(1, id); });
}

std::vector<AlertEvent> Store::alert_events(std::int64_t alert_id) const {
  return all_rows<AlertEvent>(impl_->db,
                              std::string("SELECT ") + kEventColumns + " FROM alert_event WHERE alert_id = ?1 ORDER BY id",
                              event_of, [&](sql::Statement& s) { s.bind(1, alert_id); });
}

std::optional<AlertEvent> Store::alert_event(std::int64_t event_id) const { return read_event(impl_->db, event_id); }

std::vector<Delivery> Store::deliveries(std::int64_t alert_id) const {
  return all_rows<Delivery>(impl_->db,
                            std::string("SELECT ") + kDeliveryColumns +
                                " FROM alert_outbox d JOIN alert_event e ON e.id = d.event_id "
                                "WHERE e.alert_id = ?1 ORDER BY d.id",
                            delivery_of, [&](sql::Statement& s) { s.bind(1, alert_id); });
}

Result<bool> Store::ack_alert(std::int64_t id, const std::string& by, const std::string& comment) {
  sql::Database& db = impl_->db;
  sql::Transaction tx(db);
  if (auto r = tx.begin(sql::Transaction::kImmediate); !r) return Error{r.error()};
  const auto a = alert(id);
  if (!a) return false;
  if (a->state != "open") return make_error("alert " + std::to_string(id) + " has cleared; there is nothing to acknowledge");
  const std::string at = now_iso();
  auto s = sql::Statement::prepare(db, "UPDATE alert SET acked_by = ?1, acked_at = ?2, ack_comment = nullif(?3, '') "
                                       "WHERE id = ?4");
  if (!s) return Error{s.error()};
  s.value().bind(1, by);
  s.value().bind(2, at);
  s.value().bind(3, comment);
  s.value().bind(4, id);
  if (auto r = run_once(s.value()); !r) return Error{r.error()};
  if (auto e = insert_event(db, id, at, "ack", a->severity, std::nullopt, std::nullopt, by, comment); !e) {
    return Error{e.error()};
  }
  if (auto r = tx.commit(); !r) return Error{r.error()};
  return true;
}

Result<bool> Store::shelve_alert(std::int64_t id, const std::string& by, double until_unix,
                                 const std::string& comment, double now_unix) {
  sql::Database& db = impl_->db;
  sql::Transaction tx(db);
  if (auto r = tx.begin(sql::Transaction::kImmediate); !r) return Error{r.error()};
  const auto a = alert(id);
  if (!a) return false;
  if (a->state != "open") return make_error("alert " + std::to_string(id) + " has cleared; there is nothing to shelve");
  const bool unshelve = until_unix <= now_unix;
  auto s = sql::Statement::prepare(db, "UPDATE alert SET shelved_until = ?1, shelved_by = nullif(?2, ''), "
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
  if (auto r = run_once(s.value()); !r) return Error{r.error()};
  const std::string note = unshelve ? comment : "until " + format_iso8601(until_unix) + (comment.empty() ? "" : ": " + comment);
  if (auto e = insert_event(db, id, now_iso(), unshelve ? "unshelve" : "shelve", a->severity, std::nullopt,
                            std::nullopt, by, note);
      !e) {
    return Error{e.error()};
  }
  if (auto r = tx.commit(); !r) return Error{r.error()};
  return true;
}

std::map<std::string, std::int64_t> Store::open_alert_counts() const {
  return counts_of(impl_->db, "SELECT severity, count(*) FROM alert WHERE state = 'open' GROUP BY severity");
}

std::map<std::string, std::int64_t> Store::delivery_counts() const {
  return counts_of(impl_->db, "SELECT state, count(*) FROM alert_outbox GROUP BY state");
}

std::vector<Delivery> Store::due_deliveries(double now_unix, const std::string& url) const {
  // The oldest pending row of each URL, if it is due.
  return all_rows<Delivery>(impl_->db,
                            std::string("SELECT ") + kDeliveryColumns +
                                " FROM alert_outbox d JOIN alert_event e ON e.id = d.event_id "
                                "WHERE d.id IN (SELECT min(id) FROM alert_outbox WHERE state = 'pending' "
                                "AND (?2 = '' OR url = ?2) GROUP BY url) "
                                "AND d.next_attempt_at <= ?1 ORDER BY d.id",
                            delivery_of, [&](sql::Statement& s) {
                              s.bind(1, now_unix);
                              s.bind(2, url);
                            });
}

Result<bool> Store::delivery_succeeded(std::int64_t id) {
  auto s = sql::Statement::prepare(impl_->db, "UPDATE alert_outbox SET state = 'delivered', attempts = attempts + 1, "
                                              "delivered_at = ?1, last_error = NULL WHERE id = ?2");
  if (!s) return Error{s.error()};
  s.value().bind(1, now_iso());
  s.value().bind(2, id);
  return run_once(s.value());
}

Result<bool> Store::delivery_failed(std::int64_t id, const std::string& error, double next_attempt_unix) {
  auto s = sql::Statement::prepare(impl_->db, "UPDATE alert_outbox SET attempts = attempts + 1, last_error = ?1, "
                                              "next_attempt_at = ?2 WHERE id = ?3");
  if (!s) return Error{s.error()};
  s.value().bind(1, error);
  s.value().bind(2, next_attempt_unix);
  s.value().bind(3, id);
  return run_once(s.value());
}

Result<std::size_t> Store::expire_deliveries(double created_before_unix) {
  auto s = sql::Statement::prepare(impl_->db, "UPDATE alert_outbox SET state = 'expired' "
                                              "WHERE state = 'pending' AND created_at < ?1");
  if (!s) return Error{s.error()};
  s.value().bind(1, created_before_unix);
  if (auto r = run_once(s.value()); !r) return Error{r.error()};
  return static_cast<std::size_t>(impl_->db.changes());
}

}  // namespace staracc::store
