// SPDX-License-Identifier: Apache-2.0
#include "staracc/store/store.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <limits>
#include <thread>

#include "migrations.hpp"
#include "repositories.hpp"
#include "sql.hpp"
#include "sql_blocks.hpp"
#include "staracc/core/time.hpp"

namespace staracc::store {
namespace {

int version_of(const char* migration_name) { return std::atoi(migration_name); }

// WAL: readers do not block the writer, and a crash loses at most the open
// transaction. synchronous=NORMAL is durable across a process crash in WAL mode.
// Switching a new database to WAL needs it to itself, and SQLite answers "database
// is locked" at once, without waiting, while another process is opening it too:
// try again for up to 5 s, as the busy timeout would.
Result<void> set_pragmas(sql::Database& d) {
  for (int attempt = 0;; ++attempt) {
    auto r = d.exec("PRAGMA journal_mode=WAL");
    if (r) break;
    if (attempt == 100 || r.kind() != ErrorKind::kBusy) return r;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  for (const char* pragma : {"PRAGMA synchronous=NORMAL", "PRAGMA foreign_keys=ON"}) {
    if (auto r = d.exec(pragma); !r) return r;
  }
  return {};
}

// The schema version the store is at: SQLite's PRAGMA user_version, and on PostgreSQL
// the one row of staracc_schema (which migrate() makes: migrations cannot make what
// tells them apart). 0 for a new store.
Result<int> schema_version_of(sql::Database& d) {
  const bool postgres = d.dialect() == sql::Dialect::kPostgres;
  if (postgres) {
    auto made = sql::Statement::prepare(d, "SELECT to_regclass('staracc_schema') IS NOT NULL");
    if (!made) return made.failure();
    auto yes = made.value().first_row([](const sql::Statement& row) { return row.column_int(0); });
    if (!yes) return yes.failure();
    if (yes.value().value_or(0) == 0) return 0;
  }
  auto s = sql::Statement::prepare(
      d, postgres ? "SELECT max(version) FROM staracc_schema" : "PRAGMA user_version");
  if (!s) return s.failure();
  auto version = s.value().first_row([](const sql::Statement& row) { return row.column_int(0); });
  if (!version) return version.failure();
  return static_cast<int>(version.value().value_or(0));
}

std::string set_version_sql(sql::Dialect dialect, int v) {
  return dialect == sql::Dialect::kPostgres
             ? "DELETE FROM staracc_schema; INSERT INTO staracc_schema VALUES (" +
                   std::to_string(v) + ");"
             : "PRAGMA user_version = " + std::to_string(v) + ";";
}

Result<int> migrate_locked(sql::Database& d);

// Applies the migrations above the store's version: the write lock first, then the
// version again, so two processes opening a new store at once both succeed, the
// second finding the first one's work done. The version reached.
//
// SQLite changes a table's key only by rebuilding the table (010), which its foreign
// keys forbid while they are on: they are off during the migration, which checks them
// all before it commits, as SQLite's ALTER TABLE page asks.
Result<int> migrate(sql::Database& d) {
  if (d.dialect() == sql::Dialect::kPostgres) return migrate_locked(d);
  if (auto r = d.exec("PRAGMA foreign_keys=OFF"); !r) return r.failure();
  auto at = migrate_locked(d);
  if (auto r = d.exec("PRAGMA foreign_keys=ON"); !r) return r.failure();
  return at;
}

// The first row of PRAGMA foreign_key_check, as a message; none when every key holds.
Result<std::optional<std::string>> broken_foreign_key(const sql::Database& d) {
  auto s = sql::Statement::prepare(d, "PRAGMA foreign_key_check");
  if (!s) return s.failure();
  return s.value().first_row([](const sql::Statement& row) {
    return "a row of " + row.column_text(0) + " names a missing row of " + row.column_text(2);
  });
}

Result<int> migrate_locked(sql::Database& d) {
  sql::Transaction tx(d);
  if (auto r = tx.begin(sql::Transaction::kImmediate); !r) return r.failure();
  if (d.dialect() == sql::Dialect::kPostgres) {
    if (auto r = d.exec("CREATE TABLE IF NOT EXISTS staracc_schema (version bigint NOT NULL)"); !r)
      return r.failure();
  }
  auto version = schema_version_of(d);
  if (!version) return version.failure();
  int at = version.value();
  for (const Migration& m : migrations(d.dialect())) {
    const int v = version_of(m.name);
    if (v <= at) continue;
    if (auto r = d.exec(std::string(m.sql) + "\n" + set_version_sql(d.dialect(), v)); !r) {
      return r.failure().in(std::string("migration ") + m.name + " failed: ");
    }
    // Version 8 moves the samples of SQLite's row tables into blocks, which SQL
    // cannot pack (PostgreSQL's schema began with blocks).
    if (v == 8 && d.dialect() == sql::Dialect::kSqlite) {
      if (auto r = pack_sample_rows(d); !r)
        return r.failure().in(std::string("migration ") + m.name + " failed: ");
    }
    at = v;
  }
  if (d.dialect() == sql::Dialect::kSqlite) {
    auto broken = broken_foreign_key(d);
    if (!broken) return broken.failure();
    if (broken.value())
      return make_error("the migrated store is not consistent: " + *broken.value());
  }
  if (auto r = tx.commit(); !r) return r.failure();
  return at;
}

struct MissionRow {
  std::int64_t id;
  std::string name;
};

Result<std::vector<MissionRow>> mission_rows(const sql::Database& d) {
  return all_rows<MissionRow>(d, "SELECT id, name FROM mission ORDER BY name",
                              [](const sql::Statement& s) {
                                return MissionRow{s.column_int(0), s.column_text(1)};
                              });
}

std::string names_of(const std::vector<MissionRow>& rows) {
  std::string out;
  for (const MissionRow& m : rows) {
    if (!out.empty()) out += ", ";
    out += m.name.empty() ? "(unnamed)" : m.name;
  }
  return out.empty() ? "none" : out;
}

// The mission a Store is asked for, by Store::open's rules: its id and name. What it
// reads and what it writes are one IMMEDIATE transaction when it may write, so two
// processes naming a new mission at once make it once.
Result<MissionRow> take_mission(sql::Database& d, const std::string& name, MissionUse use) {
  auto rows = mission_rows(d);
  if (!rows) return rows.failure();
  auto find = [&](const std::vector<MissionRow>& all) -> std::optional<MissionRow> {
    for (const MissionRow& m : all) {
      if (m.name == name) return m;
    }
    if (all.size() == 1 && all.front().name.empty()) return all.front();
    return std::nullopt;
  };
  if (name.empty()) {
    if (rows.value().size() == 1) return rows.value().front();
    return make_error("the store holds " + std::to_string(rows.value().size()) + " missions (" +
                      names_of(rows.value()) + "): name one");
  }
  auto found = find(rows.value());
  if (found && found->name == name) return *found;
  if (use == MissionUse::kExisting) {
    if (found) return *found;  // the unnamed one, read as it is
    return make_error("no mission " + name + " in the store (it holds " + names_of(rows.value()) +
                      ")");
  }
  sql::Transaction tx(d);
  if (auto r = tx.begin(sql::Transaction::kImmediate); !r) return r.failure();
  rows = mission_rows(d);  // again, under the write lock
  if (!rows) return rows.failure();
  found = find(rows.value());
  std::int64_t id = 0;
  if (found && found->name == name) {
    id = found->id;
  } else if (found) {
    auto s = sql::Statement::prepare(d, "UPDATE mission SET name = ?1 WHERE id = ?2");
    if (!s) return s.failure();
    s.value().bind(1, name);
    s.value().bind(2, found->id);
    if (auto r = s.value().run(); !r) return r.failure();
    id = found->id;
  } else {
    auto s = sql::Statement::prepare(d, "INSERT INTO mission (name) VALUES (?1) RETURNING id");
    if (!s) return s.failure();
    s.value().bind(1, name);
    auto made = inserted_id(s.value());
    if (!made) return made.failure();
    id = made.value();
  }
  if (auto r = tx.commit(); !r) return r.failure();
  return MissionRow{id, name};
}

}  // namespace

// The repositories of one mission over one connection.
struct MissionRepositories {
  MissionRepositories(sql::Database& db, std::int64_t mission)
      : samples(db, mission),
        orbits(db, mission),
        jobs(db, mission),
        alerts(db, mission),
        outbox(db, mission) {}
  SqlSamples samples;
  SqlOrbits orbits;
  SqlJobs jobs;
  SqlAlerts alerts;
  SqlOutbox outbox;
};

struct Store::Impl {
  explicit Impl(sql::Database d) : db(std::move(d)) {}
  sql::Database db;
  int version = 0;
  std::int64_t mission_id = 0;
  std::string mission;
  std::optional<MissionRepositories> repositories;  // once the mission is known
};

std::string scoped(std::string_view text, std::int64_t mission) {
  static constexpr std::string_view kToken = "{mission}";
  const std::string id = std::to_string(mission);
  std::string out;
  out.reserve(text.size() + 8);
  for (std::size_t at = 0;;) {
    const std::size_t next = text.find(kToken, at);
    out += text.substr(at, next == std::string_view::npos ? std::string_view::npos : next - at);
    if (next == std::string_view::npos) return out;
    out += id;
    at = next + kToken.size();
  }
}

Result<sql::Statement*> CachedStatement::get(const sql::Database& db) {
  if (!statement_) {
    auto s = sql::Statement::prepare(db, text_);
    if (!s) return s.failure();
    statement_.emplace(std::move(s).value());
  }
  return &*statement_;
}

Result<std::map<std::string, std::int64_t>> counts_of(const sql::Database& db,
                                                      const std::string& text) {
  auto rows = all_rows<std::pair<std::string, std::int64_t>>(db, text, [](const sql::Statement& s) {
    return std::pair{s.column_text(0), s.column_int(1)};
  });
  if (!rows) return rows.failure();
  return std::map<std::string, std::int64_t>(rows.value().begin(), rows.value().end());
}

bool is_postgres_location(const std::string& location) {
  return sql::is_postgres_location(location);
}

std::string redacted_location(const std::string& location) { return sql::redacted(location); }

Store::Store(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Store::Store(Store&&) noexcept = default;
Store& Store::operator=(Store&&) noexcept = default;
Store::~Store() = default;

Result<sql::Database> open_upgraded(const std::string& location, bool create, int& version) {
  auto db = sql::Database::open(location, create);
  if (!db) return db.failure();
  auto fail = [&](const Error& e) { return e.in(sql::redacted(location) + ": "); };
  const sql::Dialect dialect = db.value().dialect();
  const auto& all = migrations(dialect);
  const int newest = all.empty() ? 0 : version_of(all.back().name);
  if (dialect == sql::Dialect::kSqlite) {
    if (auto r = set_pragmas(db.value()); !r) return fail(r.failure());
  }
  auto at = schema_version_of(db.value());
  if (!at) return fail(at.failure());
  version = at.value();
  if (version < newest) {
    auto migrated = migrate(db.value());
    if (!migrated) return fail(migrated.failure());
    version = migrated.value();
  }
  if (version > newest) {
    return fail(make_error("schema version " + std::to_string(version) +
                           " is newer than this staracc knows (" + std::to_string(newest) +
                           "); upgrade staracc"));
  }
  return db;
}

Result<Store> Store::open(const std::string& location, const std::string& mission, MissionUse use) {
  int version = 0;
  // A reader, or a writer of a mission that must exist, never makes a database: a
  // store deleted under a running daemon stays missing rather than coming back empty.
  auto db = open_upgraded(location, use == MissionUse::kCreate, version);
  if (!db) return db.failure();
  auto impl = std::make_unique<Impl>(std::move(db).value());
  impl->version = version;
  auto fail = [&](const Error& e) { return e.in(sql::redacted(location) + ": "); };
  auto taken = take_mission(impl->db, mission, use);
  if (!taken) return fail(taken.failure());
  impl->mission_id = taken.value().id;
  impl->mission = taken.value().name;
  impl->repositories.emplace(impl->db, impl->mission_id);
  return Store(std::move(impl));
}

Result<Store> Store::open(const std::string& location, const mission::MissionDictionary& dictionary,
                          MissionUse use) {
  auto s = open(location, dictionary.mission, use);
  if (!s) return s;
  if (auto r = s.value().register_dictionary(dictionary.json); !r)
    return r.failure().in(sql::redacted(location) + ": ");
  return s;
}

int Store::schema_version() const { return impl_->version; }
bool Store::connection_lost() const { return impl_->db.lost(); }

namespace {

Result<void> check_database(const sql::Database& db, bool full) {
  if (db.dialect() != sql::Dialect::kSqlite) return {};
  auto s =
      sql::Statement::prepare(db, full ? "PRAGMA integrity_check(5)" : "PRAGMA quick_check(5)");
  if (!s) return s.failure();
  std::string problems;
  auto each = s.value().each_row([&](const sql::Statement& row) {
    const std::string line = row.column_text(0);
    if (line == "ok") return;
    if (!problems.empty()) problems += "; ";
    problems += line;
  });
  if (!each) return each.failure();
  if (problems.empty()) return {};
  return make_error(ErrorKind::kCorrupt,
                    "the store is damaged (" + problems +
                        "): restore it from a backup, or rebuild it by ingesting its raw archives "
                        "(DB.raw/) and archive files into a new store");
}

}  // namespace

Result<void> Store::check(bool full) const { return check_database(impl_->db, full); }

Result<void> Store::check_location(const std::string& location, bool full) {
  auto db = sql::Database::open(location, /*create=*/false);
  if (!db) return db.failure().in(sql::redacted(location) + ": ");
  return check_database(db.value(), full);
}
const std::string& Store::mission() const { return impl_->mission; }

Result<std::vector<std::string>> Store::missions() const {
  auto rows = mission_rows(impl_->db);
  if (!rows) return rows.failure();
  std::vector<std::string> out;
  for (const MissionRow& m : rows.value()) out.push_back(m.name);
  return out;
}

Result<std::string> Store::mission_dictionary(const std::string& mission) const {
  auto s = sql::Statement::prepare(impl_->db, "SELECT dictionary FROM mission WHERE name = ?1");
  if (!s) return s.failure();
  s.value().bind(1, mission);
  auto text = s.value().first_row([](const sql::Statement& row) { return row.column_text(0); });
  if (!text) return text.failure();
  return text.value().value_or(std::string());
}

Result<void> Store::register_dictionary(const std::string& dictionary_json) {
  // Read first: a daemon's every connection registers it, and an unchanged
  // dictionary is no write.
  auto now = mission_dictionary(impl_->mission);
  if (!now) return now.failure();
  if (now.value() == dictionary_json) return {};
  auto s = sql::Statement::prepare(impl_->db, "UPDATE mission SET dictionary = ?1 WHERE id = ?2");
  if (!s) return s.failure();
  s.value().bind(1, dictionary_json);
  s.value().bind(2, impl_->mission_id);
  return s.value().run();
}

SampleRepository& Store::samples() { return impl_->repositories->samples; }
const SampleRepository& Store::samples() const { return impl_->repositories->samples; }
OrbitRepository& Store::orbits() { return impl_->repositories->orbits; }
const OrbitRepository& Store::orbits() const { return impl_->repositories->orbits; }
JobQueue& Store::jobs() { return impl_->repositories->jobs; }
const JobQueue& Store::jobs() const { return impl_->repositories->jobs; }
AlertRepository& Store::alerts() { return impl_->repositories->alerts; }
const AlertRepository& Store::alerts() const { return impl_->repositories->alerts; }
Outbox& Store::outbox() { return impl_->repositories->outbox; }
const Outbox& Store::outbox() const { return impl_->repositories->outbox; }

Result<std::map<std::string, std::int64_t>> Store::table_counts() const {
  std::map<std::string, std::int64_t> out;
  // The samples of the block tables keep the names of the row tables they were.
  const std::pair<const char*, const char*> counts[] = {
      {"attitude_sample",
       "SELECT coalesce(sum(n), 0) FROM attitude_block WHERE unit_id IN "
       "(SELECT id FROM unit WHERE mission_id = {mission})"},
      {"aux_sample",
       "SELECT coalesce(sum(n), 0) FROM aux_block WHERE unit_id IN "
       "(SELECT id FROM unit WHERE mission_id = {mission})"},
      {"orbit_angle_sample",
       "SELECT count(*) FROM orbit_angle_sample WHERE unit_id IN "
       "(SELECT id FROM unit WHERE mission_id = {mission})"},
      {"dual_sample", "SELECT count(*) FROM dual_sample WHERE mission_id = {mission}"},
      {"ingest_source", "SELECT count(*) FROM ingest_source WHERE mission_id = {mission}"}};
  for (const auto& [t, query] : counts) {
    auto s = sql::Statement::prepare(impl_->db, scoped(query, impl_->mission_id));
    if (!s) return s.failure();
    auto n = s.value().first_row([](const sql::Statement& row) { return row.column_int(0); });
    if (!n) return n.failure();
    out[t] = n.value().value_or(0);
  }
  return out;
}

}  // namespace staracc::store
