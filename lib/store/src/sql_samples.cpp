// SPDX-License-Identifier: Apache-2.0
// The samples repository in SQL: the ingest writer (batched IMMEDIATE transactions
// with their commit log span and raw checkpoint), sources, and reading back.

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "repositories.hpp"
#include "sql_blocks.hpp"
#include "staracc/link/counters_json.hpp"

namespace staracc::store {
namespace {

// The columns of the orbit-frame and dual rows, in the order in which both ways of
// storing them give their values: an INSERT per row (SQLite), or COPY (PostgreSQL).
constexpr const char* kAngleColumns =
    "unit_id, time, roll_deg, pitch_deg, yaw_deg, valid, source_id";
constexpr const char* kDualColumns =
    "time, orbit, arg_lat_deg, time_a, qa0, qa1, qa2, qa3, valid_a, time_b, qb0, qb1, qb2, qb3, "
    "valid_b, source_id";

// A dual-unit sample as read back: columns in the order of the SELECT below.
telemetry::DualSample dual_of(const sql::Statement& s) {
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
  return d;
}

}  // namespace

// The state of one ingest, and its SQL.
struct IngestState {
  IngestState(sql::Database& d, std::int64_t m) : db(d), mission(m) {}
  sql::Database& db;
  std::int64_t mission;
  std::int64_t source_id = 0;
  std::string source_name;
  std::vector<std::int64_t> unit_ids;  // by mission unit index
  std::vector<std::string> unit_names;
  std::size_t batch_rows = 20000;
  SampleBatch pending;               // what the sink calls gathered, not yet stored
  std::optional<std::string> error;  // the first storing error of the sink calls
  sql::Statement angles, dual, source_done, source_failed, log_commit, checkpoint;
  // The 2 s series go into blocks of columns (sample_blocks.hpp), a batch's samples
  // first gathered per unit.
  std::optional<BlockWriter<telemetry::AttitudeSample>> attitude_blocks;
  std::optional<BlockWriter<telemetry::AuxSample>> aux_blocks;
  std::vector<std::vector<telemetry::AttitudeSample>> attitude_of_unit;
  std::vector<std::vector<telemetry::AuxSample>> aux_of_unit;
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
  Result<void> insert(sql::Statement& s, StoreCount& count, double time, BatchCounts& b) {
    if (auto r = s.run(); !r) return r;
    if (db.changes() == 1) {
      ++count.stored;
      b.min_time = std::min(b.min_time, time);
      b.max_time = std::max(b.max_time, time);
    } else {
      ++count.duplicates;  // ON CONFLICT DO NOTHING met the sample's unique key
    }
    return {};
  }

  Result<void> bad_unit(std::size_t unit) const {
    return make_error("a sample of unit index " + std::to_string(unit) + ", but the mission has " +
                      std::to_string(unit_ids.size()) + " unit(s)");
  }

  Result<void> insert_all(const SampleBatch& batch, BatchCounts& b) {
    if (auto r = store_blocks(batch.attitude, *attitude_blocks, attitude_of_unit, b.attitude, b);
        !r) {
      return r;
    }
    if (auto r = store_blocks(batch.aux, *aux_blocks, aux_of_unit, b.aux, b); !r) return r;
    if (db.dialect() == sql::Dialect::kPostgres) return copy_rows(batch, b);
    for (const auto& [unit, a] : batch.orbit_angles) {
      if (auto r = insert_angles(unit, a, b); !r) return r;
    }
    for (const telemetry::DualSample& d : batch.dual) {
      if (auto r = insert_dual(d, b); !r) return r;
    }
    return {};
  }

  // A batch's samples of one kind, per unit into that unit's blocks.
  template <class Sample>
  Result<void> store_blocks(const std::vector<std::pair<std::size_t, Sample>>& samples,
                            BlockWriter<Sample>& writer, std::vector<std::vector<Sample>>& of_unit,
                            std::vector<StoreCount>& unit_counts, BatchCounts& b) {
    of_unit.resize(unit_ids.size());
    for (auto& v : of_unit) v.clear();
    for (const auto& [unit, sample] : samples) {
      if (unit >= unit_ids.size()) return bad_unit(unit);
      of_unit[unit].push_back(sample);
    }
    for (std::size_t u = 0; u < unit_ids.size(); ++u) {
      if (of_unit[u].empty()) continue;
      const auto c = writer.store(unit_ids[u], of_unit[u], source_id);
      if (!c) return c.failure();
      unit_counts[u].stored += c.value().stored;
      unit_counts[u].duplicates += c.value().duplicates;
      if (c.value().stored > 0) {
        b.min_time = std::min(b.min_time, c.value().min_time);
        b.max_time = std::max(b.max_time, c.value().max_time);
      }
    }
    return {};
  }

  Result<void> insert_angles(std::size_t unit, const telemetry::OrbitAngles& a, BatchCounts& b) {
    if (unit >= unit_ids.size()) return bad_unit(unit);
    auto& st = angles;
    st.bind(1, unit_ids[unit]);
    st.bind(2, a.time);
    st.bind(3, a.roll_deg);
    st.bind(4, a.pitch_deg);
    st.bind(5, a.yaw_deg);
    st.bind(6, std::int64_t{a.valid ? 1 : 0});
    st.bind(7, source_id);
    return insert(st, b.angles[unit], a.time, b);
  }

  Result<void> insert_dual(const telemetry::DualSample& d, BatchCounts& b) {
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
    return insert(st, b.dual, d.time, b);
  }

  // PostgreSQL: the batch's rows (orbit angles, dual samples) COPYed into a staging
  // table and merged from there in one INSERT, instead of one round trip per row. The
  // merge keeps what SQLite's row by row insert keeps: a key already stored is a
  // duplicate, and of equal keys in the batch the first (seq) is stored.
  Result<void> copy_rows(const SampleBatch& batch, BatchCounts& b) {
    std::string rows;
    rows.reserve(batch.orbit_angles.size() * 96);
    std::size_t seq = 0;
    std::vector<std::uint64_t> sent(unit_ids.size());
    for (const auto& [unit, a] : batch.orbit_angles) {
      if (unit >= unit_ids.size()) return bad_unit(unit);
      ++sent[unit];
      append_row(rows,
                 {std::to_string(seq++), std::to_string(unit_ids[unit]), sql::double_text(a.time),
                  sql::double_text(a.roll_deg), sql::double_text(a.pitch_deg),
                  sql::double_text(a.yaw_deg), a.valid ? "1" : "0", std::to_string(source_id)});
    }
    // The unit's id says the mission of an angle; a dual sample's is written.
    auto angles_stored =
        merge("orbit_angle_sample", kAngleColumns, false, "unit_id, time", "unit_id", rows, b);
    if (!angles_stored) return angles_stored.failure();
    for (std::size_t u = 0; u < unit_ids.size(); ++u) {
      const auto it = angles_stored.value().find(unit_ids[u]);
      const std::uint64_t stored = it == angles_stored.value().end() ? 0 : it->second;
      b.angles[u].stored += stored;
      b.angles[u].duplicates += sent[u] - stored;
    }
    rows.clear();
    seq = 0;
    for (const telemetry::DualSample& d : batch.dual) {
      append_row(
          rows, {std::to_string(seq++), sql::double_text(d.time), std::to_string(d.orbit),
                 sql::double_text(d.arg_lat_deg), sql::double_text(d.time_a),
                 sql::double_text(d.q_a.q0), sql::double_text(d.q_a.q1), sql::double_text(d.q_a.q2),
                 sql::double_text(d.q_a.q3), d.valid_a ? "1" : "0", sql::double_text(d.time_b),
                 sql::double_text(d.q_b.q0), sql::double_text(d.q_b.q1), sql::double_text(d.q_b.q2),
                 sql::double_text(d.q_b.q3), d.valid_b ? "1" : "0", std::to_string(source_id)});
    }
    auto dual_stored = merge("dual_sample", kDualColumns, true, "time", "0", rows, b);
    if (!dual_stored) return dual_stored.failure();
    const std::uint64_t stored = dual_stored.value().empty() ? 0 : dual_stored.value().at(0);
    b.dual.stored += stored;
    b.dual.duplicates += batch.dual.size() - stored;
    return {};
  }

  static void append_row(std::string& rows, std::initializer_list<std::string> values) {
    bool first = true;
    for (const std::string& v : values) {
      if (!first) rows += '\t';
      rows += v;
      first = false;
    }
    rows += '\n';
  }

  // `rows` (seq, then `columns`) into `table` through its staging table, with the
  // mission's id as its mission_id when it has one: the rows stored per `group` (a
  // column, or a constant for one group), and the span of their times added to the
  // batch's.
  Result<std::map<std::int64_t, std::uint64_t>> merge(const std::string& table,
                                                      const std::string& columns, bool with_mission,
                                                      const std::string& key,
                                                      const std::string& group,
                                                      const std::string& rows, BatchCounts& b) {
    std::map<std::int64_t, std::uint64_t> out;
    if (rows.empty()) return out;
    const std::string staging = "staging_" + table;
    // A temporary table per connection, emptied by each commit (and by a rollback
    // of the batch, with everything else).
    if (auto r = db.exec("CREATE TEMP TABLE IF NOT EXISTS " + staging +
                         " ON COMMIT DELETE ROWS AS SELECT 0::bigint AS seq, " + columns +
                         " FROM " + table + " WITH NO DATA");
        !r)
      return r.failure();
    if (auto r = db.copy_in("COPY " + staging + " (seq, " + columns + ") FROM STDIN", rows); !r)
      return r.failure();
    const std::string into = with_mission ? "mission_id, " + columns : columns;
    const std::string values = with_mission ? scoped("{mission}, " + columns, mission) : columns;
    auto s = sql::Statement::prepare(
        db, "WITH stored AS (INSERT INTO " + table + " (" + into + ") SELECT DISTINCT ON (" + key +
                ") " + values + " FROM " + staging + " ORDER BY " + key +
                ", seq ON CONFLICT DO NOTHING RETURNING " + group +
                " AS g, time) SELECT g, count(*), min(time), max(time) FROM stored GROUP BY g");
    if (!s) return s.failure();
    auto each = s.value().each_row([&](const sql::Statement& row) {
      out[row.column_int(0)] = static_cast<std::uint64_t>(row.column_int(1));
      b.min_time = std::min(b.min_time, row.column_double(2));
      b.max_time = std::max(b.max_time, row.column_double(3));
    });
    if (!each) return each.failure();
    return out;
  }

  // One batch in one IMMEDIATE transaction (the write lock first, so that a writer
  // never fails half way for want of it): all of it, its span in the commit log and
  // its raw checkpoint, or nothing. Counts change only once it is committed.
  Result<void> write(const SampleBatch& batch, const std::optional<RawCheckpoint>& cp) {
    if (batch.empty() && !cp) return {};
    const std::size_t units = unit_ids.size();
    BatchCounts b{std::vector<StoreCount>(units),
                  std::vector<StoreCount>(units),
                  std::vector<StoreCount>(units),
                  {}};
    sql::Transaction tx(db);
    if (auto r = tx.begin(sql::Transaction::kImmediate); !r) return r;
    if (auto r = insert_all(batch, b); !r) return r;
    if (b.max_time >= b.min_time) {
      // The span this batch stored, in the same transaction (sql_orbits.cpp).
      log_commit.bind(1, source_id);
      log_commit.bind(2, b.min_time);
      log_commit.bind(3, b.max_time);
      log_commit.bind(4, unix_now());
      if (auto r = log_commit.run(); !r) return r;
    }
    if (cp) {
      checkpoint.bind(1, cp->file);
      checkpoint.bind(2, static_cast<std::int64_t>(cp->resume_offset));
      checkpoint.bind(3, std::int64_t{cp->closed ? 1 : 0});
      checkpoint.bind(4, unix_now());
      if (auto r = checkpoint.run(); !r) return r;
    }
    if (auto r = tx.commit(); !r) return r;
    for (std::size_t u = 0; u < units; ++u) {
      *attitude_count[u] += b.attitude[u];
      *aux_count[u] += b.aux[u];
      *angle_count[u] += b.angles[u];
    }
    *dual_count += b.dual;
    return {};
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

namespace {

class SqlIngestWriter final : public IngestWriter {
 public:
  explicit SqlIngestWriter(std::unique_ptr<IngestState> state) : w_(std::move(state)) {}

  void attitude(std::size_t unit, const telemetry::AttitudeSample& s) override {
    w_->pending.attitude.emplace_back(unit, s);
    w_->maybe_store();
  }
  void aux(std::size_t unit, const telemetry::AuxSample& s) override {
    w_->pending.aux.emplace_back(unit, s);
    w_->maybe_store();
  }
  void orbit_angles(std::size_t unit, const telemetry::OrbitAngles& s) override {
    w_->pending.orbit_angles.emplace_back(unit, s);
    w_->maybe_store();
  }
  void dual(const telemetry::DualSample& s) override {
    w_->pending.dual.push_back(s);
    w_->maybe_store();
  }

  const std::optional<std::string>& error() const override { return w_->error; }

  using IngestWriter::write;
  Result<void> write(const SampleBatch& batch,
                     const std::optional<RawCheckpoint>& checkpoint) override {
    if (auto r = w_->write(batch, checkpoint); !r) return r.failure().in(w_->source_name + ": ");
    return {};
  }

  Result<void> flush() override {
    if (!w_->store_pending()) return make_error(*w_->error);
    return {};
  }

  Result<IngestSummary> finish(const telemetry::LinkCounters& counters) override {
    IngestState& w = *w_;
    if (!w.store_pending()) {
      fail(*w.error);
      return make_error(w.source_name + ": storing failed: " + *w.error);
    }
    nlohmann::json stored = nlohmann::json::object();
    for (const auto& [key, c] : w.counts)
      stored[key] = {{"stored", c.stored}, {"duplicates", c.duplicates}};
    auto& s = w.source_done;
    s.bind(1, now_iso());
    s.bind(2, link::counters_json(counters).dump(-1, ' ', false,
                                                 nlohmann::json::error_handler_t::replace));
    s.bind(3, stored.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
    s.bind(4, w.source_id);
    if (auto r = s.run(); !r) return r.failure().in(w.source_name + ": ");
    return IngestSummary{w.source_name, counters, w.counts};
  }

  void fail(const std::string& reason) override {
    IngestState& w = *w_;
    // What was committed stays; what is pending is stored too when the store is sound.
    w.store_pending();
    auto& s = w.source_failed;
    s.bind(1, now_iso());
    s.bind(2, reason);
    s.bind(3, w.source_id);
    (void)s.run();  // a failed ingest whose failure cannot be recorded stays 'running'
  }

 private:
  std::unique_ptr<IngestState> w_;
};

}  // namespace

namespace {

// The store's id of each of the mission's units, made on first use.
Result<void> register_units(sql::Database& db, const mission::MissionDictionary& mission,
                            IngestState& w) {
  auto unit_insert = sql::Statement::prepare(
      db, scoped("INSERT INTO unit (mission_id, name) VALUES ({mission}, ?1) "
                 "ON CONFLICT (mission_id, name) DO NOTHING",
                 w.mission));
  auto unit_select = sql::Statement::prepare(
      db, scoped("SELECT id FROM unit WHERE mission_id = {mission} AND name = ?1", w.mission));
  if (!unit_insert || !unit_select)
    return !unit_insert ? unit_insert.failure() : unit_select.failure();
  for (const mission::UnitInfo& u : mission.units) {
    unit_insert.value().bind(1, u.name);
    if (auto r = unit_insert.value().run(); !r) return r;
    unit_select.value().bind(1, u.name);
    auto id =
        unit_select.value().first_row([](const sql::Statement& s) { return s.column_int(0); });
    if (!id) return id.failure();
    if (!id.value()) return make_error("cannot find unit " + u.name);
    w.unit_ids.push_back(*id.value());
    w.unit_names.push_back(u.name);
  }
  return {};
}

// The source's row, running (again, for a source ingested before): its id.
Result<std::int64_t> start_source(sql::Database& db, std::int64_t mission,
                                  const std::string& source_name, const std::string& kind,
                                  std::optional<std::int64_t> size_bytes) {
  auto source = sql::Statement::prepare(
      db, scoped("INSERT INTO ingest_source (mission_id, name, kind, size_bytes, state, "
                 "started_at) VALUES ({mission}, ?1, ?2, ?3, 'running', ?4) "
                 "ON CONFLICT (name) DO UPDATE SET mission_id = excluded.mission_id, "
                 "kind = excluded.kind, size_bytes = excluded.size_bytes, state = 'running', "
                 "started_at = excluded.started_at, finished_at = NULL, error = NULL "
                 "RETURNING id",
                 mission));
  if (!source) return source.failure();
  source.value().bind(1, source_name);
  source.value().bind(2, kind);
  source.value().bind(3, size_bytes);
  source.value().bind(4, now_iso());
  auto id = source.value().first_row([](const sql::Statement& s) { return s.column_int(0); });
  if (!id) return id.failure();
  if (!id.value()) return make_error("no source id");
  return *id.value();
}

// The ingest's statements, prepared once.
Result<void> prepare_ingest(IngestState& w) {
  struct {
    sql::Statement* into;
    std::string text;
  } statements[] = {
      {&w.angles, std::string("INSERT INTO orbit_angle_sample (") + kAngleColumns +
                      ") VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7) ON CONFLICT DO NOTHING"},
      {&w.dual, scoped(std::string("INSERT INTO dual_sample (mission_id, ") + kDualColumns +
                           ") VALUES ({mission}, ?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, "
                           "?12, ?13, ?14, ?15, ?16) ON CONFLICT DO NOTHING",
                       w.mission)},
      {&w.source_done,
       "UPDATE ingest_source SET state = 'complete', finished_at = ?1, counters = ?2, "
       "stored = ?3 WHERE id = ?4"},
      {&w.source_failed,
       "UPDATE ingest_source SET state = 'failed', finished_at = ?1, error = ?2 WHERE id = ?3"},
      {&w.log_commit,
       scoped("INSERT INTO commit_log (mission_id, source_id, min_time, max_time, committed_at) "
              "VALUES ({mission}, ?1, ?2, ?3, ?4)",
              w.mission)},
      {&w.checkpoint,
       "INSERT INTO raw_checkpoint (file, resume_offset, closed, updated_at) VALUES (?1, ?2, ?3, "
       "?4) "
       "ON CONFLICT (file) DO UPDATE SET resume_offset = CASE WHEN excluded.resume_offset > "
       "raw_checkpoint.resume_offset THEN excluded.resume_offset ELSE raw_checkpoint.resume_offset "
       "END, closed = CASE WHEN excluded.closed > raw_checkpoint.closed THEN excluded.closed ELSE "
       "raw_checkpoint.closed END, updated_at = excluded.updated_at"},
  };
  for (auto& s : statements) {
    auto p = sql::Statement::prepare(w.db, s.text);
    if (!p) return p.failure();
    *s.into = std::move(p).value();
  }
  auto attitude = BlockWriter<telemetry::AttitudeSample>::prepare(w.db);
  if (!attitude) return attitude.failure();
  w.attitude_blocks.emplace(std::move(attitude).value());
  auto aux = BlockWriter<telemetry::AuxSample>::prepare(w.db);
  if (!aux) return aux.failure();
  w.aux_blocks.emplace(std::move(aux).value());
  return {};
}

}  // namespace

Result<std::unique_ptr<IngestWriter>> SqlSamples::begin_ingest(
    const mission::MissionDictionary& mission, const std::string& source_name,
    const std::string& kind, std::optional<std::int64_t> size_bytes, std::size_t batch_rows) {
  auto fail = [&](const std::string& e) { return make_error(source_name + ": " + e); };
  auto w = std::make_unique<IngestState>(db_, mission_);
  w->source_name = source_name;
  w->batch_rows = std::max<std::size_t>(1, batch_rows);
  if (auto r = register_units(db_, mission, *w); !r) return fail(r.error());
  auto source_id = start_source(db_, mission_, source_name, kind, size_bytes);
  if (!source_id) return fail(source_id.error());
  w->source_id = source_id.value();
  if (auto r = prepare_ingest(*w); !r) return fail(r.error());
  for (const std::string& name : w->unit_names) {
    w->attitude_count.push_back(&w->counts["attitude/" + name]);
    w->aux_count.push_back(&w->counts["aux/" + name]);
    w->angle_count.push_back(&w->counts["orbit_angles/" + name]);
  }
  w->dual_count = &w->counts["dual"];
  return std::unique_ptr<IngestWriter>(std::make_unique<SqlIngestWriter>(std::move(w)));
}

Result<std::vector<RawCheckpoint>> SqlSamples::raw_checkpoints() const {
  return all_rows<RawCheckpoint>(
      db_, "SELECT file, resume_offset, closed FROM raw_checkpoint ORDER BY file",
      [](const sql::Statement& s) {
        return RawCheckpoint{s.column_text(0), static_cast<std::uint64_t>(s.column_int(1)),
                             s.column_int(2) == 1};
      });
}

Result<std::vector<SourceInfo>> SqlSamples::sources() const {
  return all_rows<SourceInfo>(
      db_,
      scoped("SELECT id, name, kind, size_bytes, state, started_at, finished_at, counters, "
             "stored, error FROM ingest_source WHERE mission_id = {mission} ORDER BY id",
             mission_),
      [](const sql::Statement& st) {
        SourceInfo i;
        i.id = st.column_int(0);
        i.name = st.column_text(1);
        i.kind = st.column_text(2);
        i.size_bytes = st.column_optional_int(3);
        i.state = parse_source_state(st.column_text(4)).value_or(SourceState::kFailed);
        i.started_at = st.column_text(5);
        i.finished_at = st.column_text(6);
        i.counters_json = st.column_text(7);
        i.stored_json = st.column_text(8);
        i.error = st.column_text(9);
        return i;
      });
}

SqlSamples::SqlSamples(sql::Database& db, std::int64_t mission)
    : db_(db),
      mission_(mission),
      unit_list_(
          scoped("SELECT id, name FROM unit WHERE mission_id = {mission} ORDER BY id", mission)),
      // Per unit, so that each query is a range of the (unit_id, block) primary key.
      attitude_of_unit_(blocks_query<telemetry::AttitudeSample>()),
      aux_of_unit_(blocks_query<telemetry::AuxSample>()),
      attitude_size_(blocks_size_query<telemetry::AttitudeSample>()),
      aux_size_(blocks_size_query<telemetry::AuxSample>()),
      dual_in_interval_(scoped(
          "SELECT time, orbit, arg_lat_deg, time_a, qa0, qa1, qa2, qa3, valid_a, time_b, qb0, "
          "qb1, qb2, qb3, valid_b FROM dual_sample WHERE mission_id = {mission} AND time >= ?1 "
          "AND time < ?2 ORDER BY time",
          mission)) {}

namespace {

// The rows of a cached query over [lo, hi), each read by `of` and appended to `out`.
template <class T, class Of>
Result<void> append_rows(CachedStatement& query, const sql::Database& db, double lo, double hi,
                         Of of, std::vector<T>& out) {
  auto s = query.get(db);
  if (!s) return s.failure();
  s.value()->bind(1, lo);
  s.value()->bind(2, hi);
  return s.value()->each_row([&](const sql::Statement& row) { out.push_back(of(row)); });
}

}  // namespace

Result<void> SqlSamples::load_interval(std::optional<double> from, std::optional<double> to,
                                       analysis::IntervalInput& into) const {
  const sql::Database& db = db_;
  into.from = from;
  into.to = to;
  const double lo = from.value_or(-1e300), hi = to.value_or(1e300);
  auto list = unit_list_.get(db);
  if (!list) return list.failure();
  std::vector<std::pair<std::int64_t, std::string>> units;
  if (auto r = list.value()->each_row([&](const sql::Statement& row) {
        units.emplace_back(row.column_int(0), row.column_text(1));
      });
      !r) {
    return r;
  }
  into.units.resize(units.size());
  for (std::size_t i = 0; i < units.size(); ++i) {
    analysis::UnitInput& unit = into.units[i];
    unit.name = units[i].second;
    unit.attitude.clear();
    unit.aux.clear();
    if (auto r = append_interval(attitude_of_unit_, attitude_size_, db, units[i].first, lo, hi,
                                 unit.attitude);
        !r)
      return r.failure().in("unit " + unit.name + ": ");
    if (auto r = append_interval(aux_of_unit_, aux_size_, db, units[i].first, lo, hi, unit.aux); !r)
      return r.failure().in("unit " + unit.name + ": ");
  }
  into.dual.clear();
  return append_rows(dual_in_interval_, db, lo, hi, dual_of, into.dual);
}

Result<std::vector<telemetry::AttitudeSample>> SqlSamples::attitude_page(
    const std::string& unit, std::optional<double> from, std::optional<double> to,
    std::optional<double> after, std::size_t limit) const {
  const double inf = std::numeric_limits<double>::infinity();
  auto id = all_rows<std::int64_t>(
      db_, scoped("SELECT id FROM unit WHERE mission_id = {mission} AND name = ?1", mission_),
      [](const sql::Statement& s) { return s.column_int(0); },
      [&](sql::Statement& s) { s.bind(1, unit); });
  if (!id) return id.failure();
  std::vector<telemetry::AttitudeSample> out;
  if (id.value().empty() || limit == 0) return out;
  // From the block that `after` is in: a page reads its own blocks only. A sample at
  // `after` itself was on the previous page: the page starts at the next double.
  const double lo = std::max(from.value_or(-inf), after ? std::nextafter(*after, inf) : -inf);
  const double hi = to.value_or(inf);
  auto s = sql::Statement::prepare(db_, blocks_query<telemetry::AttitudeSample>());
  if (!s) return s.failure();
  bind_block_range(s.value(), id.value().front(), lo, hi);
  while (out.size() < limit) {
    auto row = s.value().step();
    if (!row) return row.failure();
    if (!row.value()) break;
    if (auto r = blocks::append(s.value().column_blob(0), lo, hi, out); !r) return r.failure();
  }
  if (out.size() > limit) out.resize(limit);
  return out;
}

Result<std::vector<std::pair<std::string, std::int64_t>>> SqlSamples::units() const {
  return all_rows<std::pair<std::string, std::int64_t>>(
      db_,
      scoped("SELECT u.name, (SELECT coalesce(sum(b.n), 0) FROM attitude_block b "
             "WHERE b.unit_id = u.id) FROM unit u WHERE u.mission_id = {mission} ORDER BY u.id",
             mission_),
      [](const sql::Statement& s) {
        return std::pair{s.column_text(0), s.column_int(1)};
      });
}

}  // namespace staracc::store
