#include "sqlite.hpp"

#include <sqlite3.h>

#include <chrono>
#include <string>
#include <thread>
#include <utility>

namespace staracc::store::sql {
namespace {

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

}  // namespace

Result<Database> Database::open(const std::string& path) {
  sqlite3* db = nullptr;
  const int rc = sqlite3_open_v2(
      path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    std::string msg = db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
    sqlite3_close(db);
    return make_error(path + ": cannot open the database: " + msg);
  }
  sqlite3_busy_handler(db, wait_for_the_writer, nullptr);
  return Database(db);
}

Database::Database(Database&& o) noexcept : db_(std::exchange(o.db_, nullptr)) {}
Database& Database::operator=(Database&& o) noexcept {
  if (this != &o) {
    sqlite3_close(db_);
    db_ = std::exchange(o.db_, nullptr);
  }
  return *this;
}
Database::~Database() { sqlite3_close(db_); }

Result<void> Database::exec(const std::string& sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    std::string msg = err != nullptr ? err : "unknown error";
    sqlite3_free(err);
    return make_error(msg);
  }
  return {};
}

std::int64_t Database::last_insert_rowid() const { return sqlite3_last_insert_rowid(db_); }
int Database::changes() const { return sqlite3_changes(db_); }
std::string Database::error_message() const { return sqlite3_errmsg(db_); }

Result<Statement> Statement::prepare(const Database& db, const std::string& sql) {
  sqlite3_stmt* s = nullptr;
  if (sqlite3_prepare_v3(db.handle(), sql.c_str(), -1, SQLITE_PREPARE_PERSISTENT, &s, nullptr) !=
      SQLITE_OK) {
    return make_error("cannot prepare '" + sql + "': " + db.error_message());
  }
  return Statement(s, db.handle());
}

Statement::Statement(Statement&& o) noexcept
    : stmt_(std::exchange(o.stmt_, nullptr)),
      db_(std::exchange(o.db_, nullptr)),
      bind_error_(std::exchange(o.bind_error_, std::nullopt)),
      step_failed_(std::exchange(o.step_failed_, false)) {}
Statement& Statement::operator=(Statement&& o) noexcept {
  if (this != &o) {
    sqlite3_finalize(stmt_);
    stmt_ = std::exchange(o.stmt_, nullptr);
    db_ = std::exchange(o.db_, nullptr);
    bind_error_ = std::exchange(o.bind_error_, std::nullopt);
    step_failed_ = std::exchange(o.step_failed_, false);
  }
  return *this;
}
Statement::~Statement() { sqlite3_finalize(stmt_); }

void Statement::check_bind(int rc, int index) {
  if (rc != SQLITE_OK && !bind_error_) {
    bind_error_ = "cannot bind parameter " + std::to_string(index) + ": " + sqlite3_errstr(rc);
  }
}

void Statement::bind(int i, double v) { check_bind(sqlite3_bind_double(stmt_, i, v), i); }
void Statement::bind(int i, std::int64_t v) { check_bind(sqlite3_bind_int64(stmt_, i, v), i); }
void Statement::bind(int i, const std::string& v) {
  check_bind(sqlite3_bind_text64(stmt_, i, v.data(), v.size(), SQLITE_TRANSIENT, SQLITE_UTF8), i);
}
void Statement::bind_null(int i) { check_bind(sqlite3_bind_null(stmt_, i), i); }
void Statement::bind(int i, std::span<const std::uint8_t> v) {
  check_bind(sqlite3_bind_blob64(stmt_, i, v.data(), v.size(), SQLITE_TRANSIENT), i);
}

Result<bool> Statement::step() {
  if (bind_error_) return make_error(*bind_error_);
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  step_failed_ = true;
  return make_error(sqlite3_errmsg(db_));
}

Result<void> Statement::reset() {
  // sqlite3_reset repeats the error of a failed step, which step() has returned.
  const int rc = sqlite3_reset(stmt_);
  const bool new_error = rc != SQLITE_OK && !step_failed_ && !bind_error_;
  std::string message = new_error ? sqlite3_errmsg(db_) : "";
  bind_error_.reset();
  step_failed_ = false;
  if (const int cleared = sqlite3_clear_bindings(stmt_); cleared != SQLITE_OK && !new_error) {
    return make_error(std::string("cannot clear bindings: ") + sqlite3_errstr(cleared));
  }
  if (new_error) return make_error(message);
  return {};
}

Result<void> Statement::run() {
  auto r = step();
  auto reset_result = reset();
  if (!r) return Error{r.error()};
  return reset_result;
}

double Statement::column_double(int i) const { return sqlite3_column_double(stmt_, i); }
std::int64_t Statement::column_int(int i) const { return sqlite3_column_int64(stmt_, i); }
std::string Statement::column_text(int i) const {
  const auto* t = sqlite3_column_text(stmt_, i);
  return t != nullptr ? reinterpret_cast<const char*>(t) : "";
}
std::span<const std::uint8_t> Statement::column_blob(int i) const {
  // The pointer first, then the size (SQLite's documented order).
  const auto* p = static_cast<const std::uint8_t*>(sqlite3_column_blob(stmt_, i));
  const int n = sqlite3_column_bytes(stmt_, i);
  if (p == nullptr || n <= 0) return {};
  return {p, static_cast<std::size_t>(n)};
}
bool Statement::column_is_null(int i) const { return sqlite3_column_type(stmt_, i) == SQLITE_NULL; }
std::optional<double> Statement::column_optional_double(int i) const {
  return column_is_null(i) ? std::nullopt : std::optional<double>(column_double(i));
}
std::optional<std::int64_t> Statement::column_optional_int(int i) const {
  return column_is_null(i) ? std::nullopt : std::optional<std::int64_t>(column_int(i));
}

Result<void> Transaction::begin(Mode mode) {
  auto r = db_.exec(mode == kImmediate ? "BEGIN IMMEDIATE" : "BEGIN");
  open_ = r.ok();
  return r;
}

Result<void> Transaction::commit() {
  auto r = db_.exec("COMMIT");
  if (r) open_ = false;
  return r;
}

Transaction::~Transaction() {
  if (open_) (void)db_.exec("ROLLBACK");
}

}  // namespace staracc::store::sql
