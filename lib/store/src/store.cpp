#include "staracc/store/store.hpp"

#include <algorithm>
#include <chrono>
#include <thread>
#include <limits>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "migrations.hpp"
#include "sqlite.hpp"
#include "store_impl.hpp"
#include "staracc/core/time.hpp"
#include "staracc/link/counters_json.hpp"

namespace staracc::store {
namespace {

int version_of(const char* migration_name) { return std::atoi(migration_name); }

}  // namespace

Store::Store(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Store::Store(Store&&) noexcept = default;
Store& Store::operator=(Store&&) noexcept = default;
Store::~Store() = default;

Result<Store> Store::open(const std::string& path) {
  auto db = sql::Database::open(path);
  if (!db) return Error{db.error()};
  auto impl = std::make_unique<Impl>(Impl{std::move(db).value(), 0, std::nullopt, std::nullopt});
  sql::Database& d = impl->db;
  // WAL: readers do not block the writer, and a crash loses at most the open
  // transaction. synchronous=NORMAL is durable across a process crash in WAL mode.
  // Switching a new database to WAL needs it to itself, and SQLite answers "database
  // is locked" at once, without waiting, while another process is opening it too:
  // try again for up to 5 s, as the busy timeout would.
  for (int attempt = 0;; ++attempt) {
    auto r = d.exec("PRAGMA journal_mode=WAL");
    if (r) break;
    if (attempt == 100 || r.error().find("locked") == std::string::npos) return make_error(path + ": " + r.error());
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  for (const char* pragma : {"PRAGMA synchronous=NORMAL", "PRAGMA foreign_keys=ON"}) {
    if (auto r = d.exec(pragma); !r) return make_error(path + ": " + r.error());
  }
  {
    auto s = sql::Statement::prepare(d, "PRAGMA user_version");
    if (!s) return make_error(path + ": " + s.error());
    if (auto row = s.value().step(); row && row.value()) impl->version = static_cast<int>(s.value().column_int(0));
  }
  const int newest_known = migrations().empty() ? 0 : version_of(migrations().back().name);
  if (impl->version < newest_known) {
    // The write lock first, then the version again: two processes opening a new store
    // at once both succeed, the second finding the first one's work done.
    sql::Transaction tx(d);
    if (auto r = tx.begin(sql::Transaction::kImmediate); !r) return make_error(path + ": " + r.error());
    {
      auto s = sql::Statement::prepare(d, "PRAGMA user_version");
      if (!s) return make_error(path + ": " + s.error());
      if (auto row = s.value().step(); row && row.value()) impl->version = static_cast<int>(s.value().column_int(0));
    }
    for (const Migration& m : migrations()) {
      const int v = version_of(m.name);
      if (v <= impl->version) continue;
      if (auto r = d.exec(std::string(m.sql) + "\nPRAGMA user_version = " + std::to_string(v) + ";"); !r) {
        return make_error(path + ": migration " + m.name + " failed: " + r.error());
      }
      impl->version = v;
    }
    if (auto r = tx.commit(); !r) return make_error(path + ": " + r.error());
  }
  const int newest = newest_known;
  if (impl->version > newest) {
    return make_error(path + ": schema version " + std::to_string(impl->version) +
                      " is newer than this staracc knows (" + std::to_string(newest) + "); upgrade staracc");
  }
  return Store(std::move(impl));
}

int Store::schema_version() const { return impl_->version; }

// --- ingest -----------------------------------------------------------------------------

struct IngestWriter::Impl {
  explicit Impl(sql::Database& d) : db(d) {}
  sql::Database& db;
  std::int64_t source_id = 0;
  std::string source_name;
  std::vector<std::int64_t> unit_ids;       // by mission unit index
  std::vector<std::string> unit_names;
  std::size_t batch_rows = 20000;
  SampleBatch pending;                      // what the sink calls gathered, not yet stored
  std::optional<std::string> error;         // the first storing error of the sink calls
  sql::Statement attitude, aux, angles, dual, source_done, source_failed, log_commit, checkpoint;
  std::map<std::string, StoreCount> counts;
  // Per unit, the count slots, so the hot path does not build map keys.
  std::vector<StoreCount*> attitude_count, aux_count, angle_count;
  StoreCount* dual_count = nullptr;

  // Counts of one batch, added to `counts` only once the batch is committed.
  struct BatchCounts {
    std::vector<StoreCount> attitude, aux, angles;
    StoreCount dual;
    double min_time = std::numeric_limits<double>::infinity();
    double max_time = -std::numeric_limits<double>::infinity();
  };

  // Runs a bound insert of a sample at `time` and counts it as stored or as a duplicate.
  Result<bool> insert(sql::Statement& s, StoreCount& count, double time, BatchCounts& b) {
    if (auto r = run_once(s); !r) return r;
    if (db.changes() == 1) {
      ++count.stored;
      b.min_time = std::min(b.min_time, time);
      b.max_time = std::max(b.max_time, time);
    } else {
      ++count.duplicates;  // INSERT OR IGNORE met the sample's unique key
    }
    return true;
  }

  Result<bool> bad_unit(std::size_t unit) const {
    return make_error("a sample of unit index " + std::to_string(unit) + ", but the mission has " +
                      std::to_string(unit_ids.size()) + " unit(s)");
  }

  Result<bool> insert_all(const SampleBatch& batch, BatchCounts& b) {
    for (const auto& [unit, a] : batch.attitude) {
      if (unit >= unit_ids.size()) return bad_unit(unit);
      auto& st = attitude;
      st.bind(1, unit_ids[unit]);
      st.bind(2, a.time);
      st.bind(3, a.q.q0);
      st.bind(4, a.q.q1);
      st.bind(5, a.q.q2);
      st.bind(6, a.q.q3);
      st.bind(7, std::int64_t{a.valid ? 1 : 0});
      st.bind(8, std::int64_t{a.mode});
      st.bind(9, source_id);
      if (auto r = insert(st, b.attitude[unit], a.time, b); !r) return r;
    }
    for (const auto& [unit, a] : batch.aux) {
      if (unit >= unit_ids.size()) return bad_unit(unit);
      auto& st = aux;
      st.bind(1, unit_ids[unit]);
      st.bind(2, a.time);
      st.bind(3, a.gray_dn);
      if (a.stars) {
        st.bind(4, std::int64_t{a.stars->detected});
        st.bind(5, std::int64_t{a.stars->guide});
        st.bind(6, std::int64_t{a.stars->attitude});
      } else {
        st.bind_null(4);
        st.bind_null(5);
        st.bind_null(6);
      }
      st.bind(7, a.mount_temp_c);
      st.bind(8, a.detector_temp_c);
      st.bind(9, a.integration_ms);
      st.bind(10, source_id);
      if (auto r = insert(st, b.aux[unit], a.time, b); !r) return r;
    }
    for (const auto& [unit, a] : batch.orbit_angles) {
      if (unit >= unit_ids.size()) return bad_unit(unit);
      auto& st = angles;
      st.bind(1, unit_ids[unit]);
      st.bind(2, a.time);
      st.bind(3, a.roll_deg);
      st.bind(4, a.pitch_deg);
      st.bind(5, a.yaw_deg);
      st.bind(6, std::int64_t{a.valid ? 1 : 0});
      st.bind(7, source_id);
      if (auto r = insert(st, b.angles[unit], a.time, b); !r) return r;
    }
    for (const telemetry::DualSample& d : batch.dual) {
      auto& st = dual;
      st.bind(1, d.time);
      st.bind(2, std::int64_t{d.orbit});
      st.bind(3, d.arg_lat_deg);
      st.bind(4, d.time_a);
      st.bind(5, d.q_a.q0);
      st.bind(6, d.q_a.q1);
      st.bind(7, d.q_a.q2);
      st.bind(8, d.q_a.q3);
      st.bind(9, std::int64_t{d.valid_a ? 1 : 0});
      st.bind(10, d.time_b);
      st.bind(11, d.q_b.q0);
      st.bind(12, d.q_b.q1);
      st.bind(13, d.q_b.q2);
      st.bind(14, d.q_b.q3);
      st.bind(15, std::int64_t{d.valid_b ? 1 : 0});
      st.bind(16, source_id);
      if (auto r = insert(st, b.dual, d.time, b); !r) return r;
    }
    return true;
  }

  // One batch in one IMMEDIATE transaction (the write lock first, so that a writer
  // never fails half way for want of it): all of it, its span in the commit log and
  // its raw checkpoint, or nothing. Counts change only once it is committed.
  Result<bool> write(const SampleBatch& batch, const std::optional<RawCheckpoint>& cp) {
    if (batch.empty() && !cp) return true;
    const std::size_t units = unit_ids.size();
    BatchCounts b{std::vector<StoreCount>(units), std::vector<StoreCount>(units), std::vector<StoreCount>(units), {}};
    sql::Transaction tx(db);
    if (auto r = tx.begin(sql::Transaction::kImmediate); !r) return r;
    if (auto r = insert_all(batch, b); !r) return r;
    if (b.max_time >= b.min_time) {
      // The span this batch stored, in the same transaction (lib/store/src/orbits.cpp).
      log_commit.bind(1, source_id);
      log_commit.bind(2, b.min_time);
      log_commit.bind(3, b.max_time);
      log_commit.bind(4, unix_now());
      if (auto r = run_once(log_commit); !r) return r;
    }
    if (cp) {
      checkpoint.bind(1, cp->file);
      checkpoint.bind(2, static_cast<std::int64_t>(cp->resume_offset));
      checkpoint.bind(3, std::int64_t{cp->closed ? 1 : 0});
      checkpoint.bind(4, unix_now());
      if (auto r = run_once(checkpoint); !r) return r;
    }
    if (auto r = tx.commit(); !r) return r;
    for (std::size_t u = 0; u < units; ++u) {
      *attitude_count[u] += b.attitude[u];
      *aux_count[u] += b.aux[u];
      *angle_count[u] += b.angles[u];
    }
    *dual_count += b.dual;
    return true;
  }

  // Stores what the sink calls gathered; on an error it stays pending.
  bool store_pending() {
    if (error) return false;
    if (pending.empty()) return true;
    if (auto r = write(pending, std::nullopt); !r) {
      error = r.error();
      return false;
    }
    pending.clear();
    return true;
  }

  void maybe_store() {
    if (pending.size() >= batch_rows) store_pending();
  }
};

StoreCount& operator+=(StoreCount& a, const StoreCount& b) {
  a.stored += b.stored;
  a.duplicates += b.duplicates;
  return a;
}

IngestWriter::IngestWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

IngestWriter::~IngestWriter() = default;

void IngestWriter::attitude(std::size_t unit, const telemetry::AttitudeSample& s) {
  impl_->pending.attitude.emplace_back(unit, s);
  impl_->maybe_store();
}

void IngestWriter::aux(std::size_t unit, const telemetry::AuxSample& s) {
  impl_->pending.aux.emplace_back(unit, s);
  impl_->maybe_store();
}

void IngestWriter::orbit_angles(std::size_t unit, const telemetry::OrbitAngles& s) {
  impl_->pending.orbit_angles.emplace_back(unit, s);
  impl_->maybe_store();
}

void IngestWriter::dual(const telemetry::DualSample& s) {
  impl_->pending.dual.push_back(s);
  impl_->maybe_store();
}

const std::optional<std::string>& IngestWriter::error() const { return impl_->error; }

Result<bool> IngestWriter::write(const SampleBatch& batch, const std::optional<RawCheckpoint>& checkpoint) {
  if (auto r = impl_->write(batch, checkpoint); !r) return make_error(impl_->source_name + ": " + r.error());
  return true;
}

Result<bool> IngestWriter::flush() {
  if (!impl_->store_pending()) return make_error(*impl_->error);
  return true;
}

Result<IngestSummary> IngestWriter::finish(const link::LinkCounters& counters) {
  Impl& w = *impl_;
  if (!w.store_pending()) {
    fail(*w.error);
    return make_error(w.source_name + ": storing failed: " + *w.error);
  }
  nlohmann::json stored = nlohmann::json::object();
  for (const auto& [key, c] : w.counts) stored[key] = {{"stored", c.stored}, {"duplicates", c.duplicates}};
  auto& s = w.source_done;
  s.bind(1, now_iso());
  s.bind(2, link::counters_json(counters).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  s.bind(3, stored.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  s.bind(4, w.source_id);
  if (auto r = run_once(s); !r) return make_error(w.source_name + ": " + r.error());
  return IngestSummary{w.source_name, counters, w.counts};
}

void IngestWriter::fail(const std::string& reason) {
  Impl& w = *impl_;
  // What was committed stays; what is pending is stored too when the store is sound.
  w.store_pending();
  auto& s = w.source_failed;
  s.bind(1, now_iso());
  s.bind(2, reason);
  s.bind(3, w.source_id);
  (void)run_once(s);
}

Result<std::unique_ptr<IngestWriter>> Store::begin_ingest(const mission::MissionDictionary& mission,
                                                          const std::string& source_name,
                                                          const std::string& kind,
                                                          std::optional<std::int64_t> size_bytes,
                                                          std::size_t batch_rows) {
  sql::Database& db = impl_->db;
  auto fail = [&](const std::string& e) { return make_error(source_name + ": " + e); };
  auto prep = [&](const char* text) { return sql::Statement::prepare(db, text); };

  auto unit_insert = prep("INSERT OR IGNORE INTO unit (name) VALUES (?1)");
  auto unit_select = prep("SELECT id FROM unit WHERE name = ?1");
  if (!unit_insert || !unit_select) return fail(!unit_insert ? unit_insert.error() : unit_select.error());
  auto w = std::make_unique<IngestWriter::Impl>(db);
  w->source_name = source_name;
  w->batch_rows = std::max<std::size_t>(1, batch_rows);
  for (const mission::UnitInfo& u : mission.units) {
    unit_insert.value().bind(1, u.name);
    if (auto r = run_once(unit_insert.value()); !r) return fail(r.error());
    unit_select.value().bind(1, u.name);
    auto row = unit_select.value().step();
    if (!row || !row.value()) return fail("cannot find unit " + u.name);
    w->unit_ids.push_back(unit_select.value().column_int(0));
    unit_select.value().reset();
    w->unit_names.push_back(u.name);
  }

  auto source = prep(
      "INSERT INTO ingest_source (name, kind, size_bytes, state, started_at) "
      "VALUES (?1, ?2, ?3, 'running', ?4) "
      "ON CONFLICT (name) DO UPDATE SET kind = excluded.kind, size_bytes = excluded.size_bytes, "
      "state = 'running', started_at = excluded.started_at, finished_at = NULL, error = NULL "
      "RETURNING id");
  if (!source) return fail(source.error());
  source.value().bind(1, source_name);
  source.value().bind(2, kind);
  size_bytes ? source.value().bind(3, *size_bytes) : source.value().bind_null(3);
  source.value().bind(4, now_iso());
  auto row = source.value().step();
  if (!row || !row.value()) return fail(row ? "no source id" : row.error());
  w->source_id = source.value().column_int(0);
  source.value().reset();

  struct {
    sql::Statement* into;
    const char* text;
  } statements[] = {
      {&w->attitude, "INSERT OR IGNORE INTO attitude_sample (unit_id, time, q0, q1, q2, q3, valid, mode, source_id) "
                     "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)"},
      {&w->aux, "INSERT OR IGNORE INTO aux_sample (unit_id, time, gray_dn, detected, guide, attitude_stars, "
                "mount_temp_c, detector_temp_c, integration_ms, source_id) "
                "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)"},
      {&w->angles, "INSERT OR IGNORE INTO orbit_angle_sample (unit_id, time, roll_deg, pitch_deg, yaw_deg, valid, "
                   "source_id) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)"},
      {&w->dual, "INSERT OR IGNORE INTO dual_sample (time, orbit, arg_lat_deg, time_a, qa0, qa1, qa2, qa3, valid_a, "
                 "time_b, qb0, qb1, qb2, qb3, valid_b, source_id) "
                 "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16)"},
      {&w->source_done, "UPDATE ingest_source SET state = 'complete', finished_at = ?1, counters = ?2, "
                        "stored = ?3 WHERE id = ?4"},
      {&w->source_failed, "UPDATE ingest_source SET state = 'failed', finished_at = ?1, error = ?2 WHERE id = ?3"},
      {&w->log_commit, "INSERT INTO commit_log (source_id, min_time, max_time, committed_at) VALUES (?1, ?2, ?3, ?4)"},
      {&w->checkpoint, "INSERT INTO raw_checkpoint (file, resume_offset, closed, updated_at) VALUES (?1, ?2, ?3, ?4) "
                       "ON CONFLICT (file) DO UPDATE SET resume_offset = max(resume_offset, excluded.resume_offset), "
                       "closed = max(closed, excluded.closed), updated_at = excluded.updated_at"},
  };
  for (auto& s : statements) {
    auto p = prep(s.text);
    if (!p) return fail(p.error());
    *s.into = std::move(p).value();
  }
  for (const std::string& name : w->unit_names) {
    w->attitude_count.push_back(&w->counts["attitude/" + name]);
    w->aux_count.push_back(&w->counts["aux/" + name]);
    w->angle_count.push_back(&w->counts["orbit_angles/" + name]);
  }
  w->dual_count = &w->counts["dual"];
  return std::unique_ptr<IngestWriter>(new IngestWriter(std::move(w)));
}

Result<std::vector<RawCheckpoint>> Store::raw_checkpoints() const {
  auto s = sql::Statement::prepare(impl_->db, "SELECT file, resume_offset, closed FROM raw_checkpoint ORDER BY file");
  if (!s) return Error{s.error()};
  std::vector<RawCheckpoint> out;
  while (true) {
    auto row = s.value().step();
    if (!row) return Error{row.error()};
    if (!row.value()) return out;
    out.push_back({s.value().column_text(0), static_cast<std::uint64_t>(s.value().column_int(1)),
                   s.value().column_int(2) == 1});
  }
}

std::vector<SourceInfo> Store::sources() const {
  std::vector<SourceInfo> out;
  auto s = sql::Statement::prepare(
      impl_->db, "SELECT id, name, kind, size_bytes, state, started_at, finished_at, counters, stored, error "
                 "FROM ingest_source ORDER BY id");
  if (!s) return out;
  auto& st = s.value();
  while (true) {
    auto row = st.step();
    if (!row || !row.value()) break;
    SourceInfo i;
    i.id = st.column_int(0);
    i.name = st.column_text(1);
    i.kind = st.column_text(2);
    if (!st.column_is_null(3)) i.size_bytes = st.column_int(3);
    i.state = st.column_text(4);
    i.started_at = st.column_text(5);
    i.finished_at = st.column_text(6);
    i.counters_json = st.column_text(7);
    i.stored_json = st.column_text(8);
    i.error = st.column_text(9);
    out.push_back(std::move(i));
  }
  return out;
}

// --- reading ----------------------------------------------------------------------------

Result<analysis::IntervalInput> Store::load_interval(std::optional<double> from,
                                                     std::optional<double> to) const {
  const sql::Database& db = impl_->db;
  analysis::IntervalInput in;
  in.from = from;
  in.to = to;
  const double lo = from.value_or(-1e300), hi = to.value_or(1e300);

  std::map<std::int64_t, std::size_t> unit_at;
  {
    auto s = sql::Statement::prepare(db, "SELECT id, name FROM unit ORDER BY id");
    if (!s) return Error{s.error()};
    while (true) {
      auto row = s.value().step();
      if (!row) return Error{row.error()};
      if (!row.value()) break;
      unit_at[s.value().column_int(0)] = in.units.size();
      in.units.push_back({s.value().column_text(1), {}, {}});
    }
  }
  auto opt = [](const sql::Statement& s, int i) {
    return s.column_is_null(i) ? std::nullopt : std::optional<double>(s.column_double(i));
  };
  auto query_unit = [&](const char* text, std::int64_t unit_id, auto&& each) -> Result<bool> {
    auto s = sql::Statement::prepare(db, text);
    if (!s) return Error{s.error()};
    s.value().bind(1, lo);
    s.value().bind(2, hi);
    s.value().bind(3, unit_id);
    while (true) {
      auto row = s.value().step();
      if (!row) return Error{row.error()};
      if (!row.value()) return true;
      each(s.value());
    }
  };
  auto query = [&](const char* text, auto&& each) -> Result<bool> {
    auto s = sql::Statement::prepare(db, text);
    if (!s) return Error{s.error()};
    s.value().bind(1, lo);
    s.value().bind(2, hi);
    while (true) {
      auto row = s.value().step();
      if (!row) return Error{row.error()};
      if (!row.value()) return true;
      each(s.value());
    }
  };
  // Per unit, so that each query is a range of the (unit_id, time) primary key rather
  // than a scan of every unit's samples.
  for (const auto& [unit_id, index] : unit_at) {
    const std::size_t u = index;
    auto r1 = query_unit("SELECT time, q0, q1, q2, q3, valid, mode FROM attitude_sample "
                         "WHERE unit_id = ?3 AND time >= ?1 AND time < ?2 ORDER BY time",
                         unit_id, [&](const sql::Statement& s) {
                           telemetry::AttitudeSample a;
                           a.time = s.column_double(0);
                           a.q = {s.column_double(1), s.column_double(2), s.column_double(3), s.column_double(4)};
                           a.valid = s.column_int(5) == 1;
                           a.mode = static_cast<std::uint8_t>(s.column_int(6));
                           in.units[u].attitude.push_back(a);
                         });
    if (!r1) return Error{r1.error()};
    auto r2 = query_unit("SELECT time, gray_dn, detected, guide, attitude_stars, mount_temp_c, "
                         "detector_temp_c, integration_ms FROM aux_sample "
                         "WHERE unit_id = ?3 AND time >= ?1 AND time < ?2 ORDER BY time",
                         unit_id, [&](const sql::Statement& s) {
                           telemetry::AuxSample a;
                           a.time = s.column_double(0);
                           a.gray_dn = opt(s, 1);
                           if (!s.column_is_null(2)) {
                             a.stars = telemetry::StarCounts{static_cast<int>(s.column_int(2)),
                                                            static_cast<int>(s.column_int(3)),
                                                            static_cast<int>(s.column_int(4))};
                           }
                           a.mount_temp_c = opt(s, 5);
                           a.detector_temp_c = opt(s, 6);
                           a.integration_ms = opt(s, 7);
                           in.units[u].aux.push_back(a);
                         });
    if (!r2) return Error{r2.error()};
  }
  auto r3 = query("SELECT time, orbit, arg_lat_deg, time_a, qa0, qa1, qa2, qa3, valid_a, time_b, qb0, qb1, "
                  "qb2, qb3, valid_b FROM dual_sample WHERE time >= ?1 AND time < ?2 ORDER BY time",
                  [&](const sql::Statement& s) {
                    telemetry::DualSample d;
                    d.time = s.column_double(0);
                    d.orbit = static_cast<std::uint32_t>(s.column_int(1));
                    d.arg_lat_deg = s.column_double(2);
                    d.time_a = s.column_double(3);
                    d.q_a = {s.column_double(4), s.column_double(5), s.column_double(6), s.column_double(7)};
                    d.valid_a = s.column_int(8) == 1;
                    d.time_b = s.column_double(9);
                    d.q_b = {s.column_double(10), s.column_double(11), s.column_double(12), s.column_double(13)};
                    d.valid_b = s.column_int(14) == 1;
                    in.dual.push_back(d);
                  });
  if (!r3) return Error{r3.error()};
  return in;
}

std::map<std::string, std::int64_t> Store::table_counts() const {
  std::map<std::string, std::int64_t> out;
  for (const char* t : {"attitude_sample", "aux_sample", "orbit_angle_sample", "dual_sample", "ingest_source"}) {
    auto s = sql::Statement::prepare(impl_->db, std::string("SELECT count(*) FROM ") + t);
    if (!s) continue;
    if (auto row = s.value().step(); row && row.value()) out[t] = s.value().column_int(0);
  }
  return out;
}

}  // namespace staracc::store
