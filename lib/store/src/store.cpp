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
    if (attempt == 100 || r.error().find("locked") == std::string::npos) return r;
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
    if (!made) return Error{made.error()};
    auto yes = made.value().first_row([](const sql::Statement& row) { return row.column_int(0); });
    if (!yes) return Error{yes.error()};
    if (yes.value().value_or(0) == 0) return 0;
  }
  auto s = sql::Statement::prepare(
      d, postgres ? "SELECT max(version) FROM staracc_schema" : "PRAGMA user_version");
  if (!s) return Error{s.error()};
  auto version = s.value().first_row([](const sql::Statement& row) { return row.column_int(0); });
  if (!version) return Error{version.error()};
  return static_cast<int>(version.value().value_or(0));
}

std::string set_version_sql(sql::Dialect dialect, int v) {
  return dialect == sql::Dialect::kPostgres
             ? "DELETE FROM staracc_schema; INSERT INTO staracc_schema VALUES (" +
                   std::to_string(v) + ");"
             : "PRAGMA user_version = " + std::to_string(v) + ";";
}

// Applies the migrations above the store's version: the write lock first, then the
// version again, so two processes opening a new store at once both succeed, the
// second finding the first one's work done. The version reached.
Result<int> migrate(sql::Database& d) {
  sql::Transaction tx(d);
  if (auto r = tx.begin(sql::Transaction::kImmediate); !r) return Error{r.error()};
  if (d.dialect() == sql::Dialect::kPostgres) {
    if (auto r = d.exec("CREATE TABLE IF NOT EXISTS staracc_schema (version bigint NOT NULL)"); !r)
      return Error{r.error()};
  }
  auto version = schema_version_of(d);
  if (!version) return Error{version.error()};
  int at = version.value();
  for (const Migration& m : migrations(d.dialect())) {
    const int v = version_of(m.name);
    if (v <= at) continue;
    if (auto r = d.exec(std::string(m.sql) + "\n" + set_version_sql(d.dialect(), v)); !r) {
      return make_error(std::string("migration ") + m.name + " failed: " + r.error());
    }
    // Version 8 moves the samples of SQLite's row tables into blocks, which SQL
    // cannot pack (PostgreSQL's schema began with blocks).
    if (v == 8 && d.dialect() == sql::Dialect::kSqlite) {
      if (auto r = pack_sample_rows(d); !r)
        return make_error(std::string("migration ") + m.name + " failed: " + r.error());
    }
    at = v;
  }
  if (auto r = tx.commit(); !r) return Error{r.error()};
  return at;
}

}  // namespace

struct Store::Impl {
  explicit Impl(sql::Database d)
      : db(std::move(d)), samples(db), orbits(db), jobs(db), alerts(db), outbox(db) {}
  sql::Database db;
  int version = 0;
  SqlSamples samples;
  SqlOrbits orbits;
  SqlJobs jobs;
  SqlAlerts alerts;
  SqlOutbox outbox;
};

Result<sql::Statement*> CachedStatement::get(const sql::Database& db) {
  if (!statement_) {
    auto s = sql::Statement::prepare(db, text_);
    if (!s) return Error{s.error()};
    statement_.emplace(std::move(s).value());
  }
  return &*statement_;
}

Result<std::map<std::string, std::int64_t>> counts_of(const sql::Database& db,
                                                      const std::string& text) {
  auto rows = all_rows<std::pair<std::string, std::int64_t>>(db, text, [](const sql::Statement& s) {
    return std::pair{s.column_text(0), s.column_int(1)};
  });
  if (!rows) return Error{rows.error()};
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

Result<Store> Store::open(const std::string& location) {
  auto db = sql::Database::open(location);
  if (!db) return Error{db.error()};
  auto impl = std::make_unique<Impl>(std::move(db).value());
  auto fail = [&](const std::string& e) { return make_error(sql::redacted(location) + ": " + e); };
  const sql::Dialect dialect = impl->db.dialect();
  const auto& all = migrations(dialect);
  const int newest = all.empty() ? 0 : version_of(all.back().name);
  if (dialect == sql::Dialect::kSqlite) {
    if (auto r = set_pragmas(impl->db); !r) return fail(r.error());
  }
  auto version = schema_version_of(impl->db);
  if (!version) return fail(version.error());
  impl->version = version.value();
  if (impl->version < newest) {
    auto migrated = migrate(impl->db);
    if (!migrated) return fail(migrated.error());
    impl->version = migrated.value();
  }
  if (impl->version > newest) {
    return fail("schema version " + std::to_string(impl->version) +
                " is newer than this staracc knows (" + std::to_string(newest) +
                "); upgrade staracc");
  }
  return Store(std::move(impl));
}

int Store::schema_version() const { return impl_->version; }

SampleRepository& Store::samples() { return impl_->samples; }
const SampleRepository& Store::samples() const { return impl_->samples; }
OrbitRepository& Store::orbits() { return impl_->orbits; }
const OrbitRepository& Store::orbits() const { return impl_->orbits; }
JobQueue& Store::jobs() { return impl_->jobs; }
const JobQueue& Store::jobs() const { return impl_->jobs; }
AlertRepository& Store::alerts() { return impl_->alerts; }
const AlertRepository& Store::alerts() const { return impl_->alerts; }
Outbox& Store::outbox() { return impl_->outbox; }
const Outbox& Store::outbox() const { return impl_->outbox; }

Result<std::map<std::string, std::int64_t>> Store::table_counts() const {
  std::map<std::string, std::int64_t> out;
  // The samples of the block tables keep the names of the row tables they were.
  const std::pair<const char*, const char*> counts[] = {
      {"attitude_sample", "SELECT coalesce(sum(n), 0) FROM attitude_block"},
      {"aux_sample", "SELECT coalesce(sum(n), 0) FROM aux_block"},
      {"orbit_angle_sample", "SELECT count(*) FROM orbit_angle_sample"},
      {"dual_sample", "SELECT count(*) FROM dual_sample"},
      {"ingest_source", "SELECT count(*) FROM ingest_source"}};
  for (const auto& [t, query] : counts) {
    auto s = sql::Statement::prepare(impl_->db, query);
    if (!s) return Error{s.error()};
    auto n = s.value().first_row([](const sql::Statement& row) { return row.column_int(0); });
    if (!n) return Error{n.error()};
    out[t] = n.value().value_or(0);
  }
  return out;
}

}  // namespace staracc::store
