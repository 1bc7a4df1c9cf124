// SPDX-License-Identifier: Apache-2.0
// The SQLite backend of the SQL layer (sql.hpp): the embedded store.

#include <sqlite3.h>

#include <chrono>
#include <string>
#include <thread>
#include <utility>

#include "sql.hpp"
#include "sql_backends.hpp"

namespace staracc::store::sql {
namespace {

// What a caller may do about an SQLite result code (result.hpp's ErrorKind): a lock
// is waited out, a full disk, a read-only or vanished file or an I/O error may pass,
// a damaged file will not.
ErrorKind kind_of(int rc) {
  switch (rc & 0xff) {  // the primary code of an extended one
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return ErrorKind::kBusy;
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
      return ErrorKind::kCorrupt;
    case SQLITE_FULL:
    case SQLITE_IOERR:
    case SQLITE_READONLY:
    case SQLITE_CANTOPEN:
    case SQLITE_PERM:
    case SQLITE_NOMEM:
      return ErrorKind::kUnavailable;
    default:
      return ErrorKind::kFailed;
  }
}

Error sqlite_error(int rc, std::string message) {
  return make_error(kind_of(rc), std::move(message));
}

// Another connection holds the write lock: wait for it, do not fail at once; give up
// after about 5 s. SQLite's own busy timeout sleeps 1, 2, 5, 10 ms... between tries,
// but the writers here (job workers, the ingest) hold the lock for a tenth of a
// millisecond: each meeting cost a worker a millisecond or more, 8 % of a two-worker
// reprocessing. Tries every 100 µs for the first 10 ms, then every millisecond.
int wait_for_the_writer(void* /*unused*/, int tries) {
  constexpr int kFast = 100, kAll = kFast + 4990;
  if (tries >= kAll) return 0;
  std::this_thread::sleep_for(tries < kFast ? std::chrono::microseconds(100)
                                            : std::chrono::microseconds(1000));
  return 1;
}

class SqliteStatement final : public StatementBackend {
 public:
  SqliteStatement(sqlite3_stmt* s, sqlite3* db) : stmt_(s), db_(db) {}
  SqliteStatement(const SqliteStatement&) = delete;
  SqliteStatement& operator=(const SqliteStatement&) = delete;
  ~SqliteStatement() override { sqlite3_finalize(stmt_); }

  void bind(int i, double v) override { check_bind(sqlite3_bind_double(stmt_, i, v), i); }
  void bind(int i, std::int64_t v) override { check_bind(sqlite3_bind_int64(stmt_, i, v), i); }
  void bind(int i, const std::string& v) override {
    check_bind(sqlite3_bind_text64(stmt_, i, v.data(), v.size(), SQLITE_TRANSIENT, SQLITE_UTF8), i);
  }
  void bind_null(int i, NullOf /*type*/) override { check_bind(sqlite3_bind_null(stmt_, i), i); }
  void bind(int i, std::span<const std::uint8_t> v) override {
    check_bind(sqlite3_bind_blob64(stmt_, i, v.data(), v.size(), SQLITE_TRANSIENT), i);
  }

  Result<bool> step() override {
    if (bind_error_) return make_error(*bind_error_);
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    step_failed_ = true;
    return sqlite_error(rc, sqlite3_errmsg(db_));
  }

  Result<void> reset() override {
    // sqlite3_reset repeats the error of a failed step, which step() has returned.
    const int rc = sqlite3_reset(stmt_);
    const bool new_error = rc != SQLITE_OK && !step_failed_ && !bind_error_;
    std::string message = new_error ? sqlite3_errmsg(db_) : "";
    bind_error_.reset();
    step_failed_ = false;
    if (const int cleared = sqlite3_clear_bindings(stmt_); cleared != SQLITE_OK && !new_error) {
      return make_error(std::string("cannot clear bindings: ") + sqlite3_errstr(cleared));
    }
    if (new_error) return sqlite_error(rc, message);
    return {};
  }

  double column_double(int i) const override { return sqlite3_column_double(stmt_, i); }
  std::int64_t column_int(int i) const override { return sqlite3_column_int64(stmt_, i); }
  std::string column_text(int i) const override {
    const auto* t = sqlite3_column_text(stmt_, i);
    return t != nullptr ? reinterpret_cast<const char*>(t) : "";
  }
  std::span<const std::uint8_t> column_blob(int i) const override {
    // The pointer first, then the size (SQLite's documented order).
    const auto* p = static_cast<const std::uint8_t*>(sqlite3_column_blob(stmt_, i));
    const int n = sqlite3_column_bytes(stmt_, i);
    if (p == nullptr || n <= 0) return {};
    return {p, static_cast<std::size_t>(n)};
  }
  bool column_is_null(int i) const override { return sqlite3_column_type(stmt_, i) == SQLITE_NULL; }
  ValueKind column_kind(int i) const override {
    switch (sqlite3_column_type(stmt_, i)) {
      case SQLITE_INTEGER:
        return ValueKind::kInteger;
      case SQLITE_FLOAT:
        return ValueKind::kReal;
      case SQLITE_TEXT:
        return ValueKind::kText;
      case SQLITE_BLOB:
        return ValueKind::kBlob;
      default:
        return ValueKind::kNull;
    }
  }
  int column_count() const override { return sqlite3_column_count(stmt_); }
  std::string column_name(int i) const override {
    const char* name = sqlite3_column_name(stmt_, i);
    return name != nullptr ? name : "";
  }

 private:
  void check_bind(int rc, int index) {
    if (rc != SQLITE_OK && !bind_error_) {
      bind_error_ = "cannot bind parameter " + std::to_string(index) + ": " + sqlite3_errstr(rc);
    }
  }
  sqlite3_stmt* stmt_ = nullptr;
  sqlite3* db_ = nullptr;
  std::optional<std::string> bind_error_;  // the first failed bind since the last reset
  bool step_failed_ = false;               // the last step's error was already returned
};

class SqliteConnection final : public ConnectionBackend {
 public:
  explicit SqliteConnection(sqlite3* db) : db_(db) {}
  SqliteConnection(const SqliteConnection&) = delete;
  SqliteConnection& operator=(const SqliteConnection&) = delete;
  ~SqliteConnection() override { sqlite3_close(db_); }

  Dialect dialect() const override { return Dialect::kSqlite; }

  Result<void> exec(const std::string& sql) override {
    char* err = nullptr;
    if (const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err); rc != SQLITE_OK) {
      std::string msg = err != nullptr ? err : "unknown error";
      sqlite3_free(err);
      return sqlite_error(rc, msg);
    }
    return {};
  }

  int changes() const override { return sqlite3_changes(db_); }

  Result<std::unique_ptr<StatementBackend>> prepare(const std::string& sql) override {
    sqlite3_stmt* s = nullptr;
    if (const int rc =
            sqlite3_prepare_v3(db_, sql.c_str(), -1, SQLITE_PREPARE_PERSISTENT, &s, nullptr);
        rc != SQLITE_OK) {
      return sqlite_error(rc, "cannot prepare '" + sql + "': " + sqlite3_errmsg(db_));
    }
    return std::unique_ptr<StatementBackend>(std::make_unique<SqliteStatement>(s, db_));
  }

  Result<void> begin(bool exclusive) override {
    return exec(exclusive ? "BEGIN IMMEDIATE" : "BEGIN");
  }

  Result<void> copy_in(const std::string& /*copy_sql*/, std::string_view /*rows*/) override {
    return make_error("COPY is PostgreSQL's; SQLite has no bulk load to use");
  }

 private:
  sqlite3* db_ = nullptr;
};

}  // namespace

Result<std::unique_ptr<ConnectionBackend>> open_sqlite(const std::string& path, bool create) {
  sqlite3* db = nullptr;
  const int rc = sqlite3_open_v2(
      path.c_str(), &db,
      SQLITE_OPEN_READWRITE | (create ? SQLITE_OPEN_CREATE : 0) | SQLITE_OPEN_NOMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    std::string msg = db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
    sqlite3_close(db);
    if (!create && (rc & 0xff) == SQLITE_CANTOPEN)
      msg += " (it does not exist, and is not made here)";
    return sqlite_error(rc, path + ": cannot open the database: " + msg);
  }
  sqlite3_busy_handler(db, wait_for_the_writer, nullptr);
  return std::unique_ptr<ConnectionBackend>(std::make_unique<SqliteConnection>(db));
}

}  // namespace staracc::store::sql
