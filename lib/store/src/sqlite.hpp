#pragma once
// A thin RAII layer over the SQLite C API, in the manner of SQLiteCpp: the database,
// prepared statements and transactions close themselves, destructors never throw, and
// the C header stays out of the public headers. Internal to the store.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <utility>

#include "staracc/core/result.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace staracc::store::sql {

class Database {
 public:
  static Result<Database> open(const std::string& path);
  Database(Database&& other) noexcept;
  Database& operator=(Database&& other) noexcept;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;
  ~Database();

  // Runs one or more statements that return no rows.
  Result<void> exec(const std::string& sql);
  std::int64_t last_insert_rowid() const;
  int changes() const;
  std::string error_message() const;
  sqlite3* handle() const { return db_; }

 private:
  explicit Database(sqlite3* db) : db_(db) {}
  sqlite3* db_ = nullptr;
};

class Statement {
 public:
  static Result<Statement> prepare(const Database& db, const std::string& sql);
  Statement() = default;  // empty until a prepared one is moved in
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement();

  // Parameters are numbered from 1, as in SQL. A bind that fails (SQLITE_RANGE,
  // SQLITE_TOOBIG, SQLITE_NOMEM) is kept and returned by the next step(), so that no
  // return code goes unchecked and a call site binds without a check per line.
  void bind(int index, double value);
  void bind(int index, std::int64_t value);
  void bind(int index, const std::string& value);
  void bind_null(int index);
  // A BLOB, copied by SQLite (the bytes need not outlive the call).
  void bind(int index, std::span<const std::uint8_t> value);
  void bind(int index, std::optional<double> value) {
    value ? bind(index, *value) : bind_null(index);
  }

  // One step: true when a row is ready, false when done; an error is a message.
  Result<bool> step();
  // Ready to bind and run again. An error here is one that step() did not report.
  Result<void> reset();

  // Runs a statement that returns no rows (or whose rows are not wanted), then resets it.
  Result<void> run();
  // Calls `each(*this)` for every row, then resets it.
  template <class Each>
  Result<void> each_row(Each&& each) {
    while (true) {
      auto row = step();
      if (!row) {
        (void)reset();
        return Error{row.error()};
      }
      if (!row.value()) return reset();
      each(static_cast<const Statement&>(*this));
    }
  }
  // The first row read by `of(*this)`, or nothing when there is none; then resets it.
  template <class Of>
  auto first_row(Of&& of) -> Result<std::optional<decltype(of(std::declval<const Statement&>()))>> {
    using T = decltype(of(std::declval<const Statement&>()));
    auto row = step();
    if (!row) {
      (void)reset();
      return Error{row.error()};
    }
    std::optional<T> out;
    if (row.value()) out = of(static_cast<const Statement&>(*this));
    if (auto r = reset(); !r) return Error{r.error()};
    return out;
  }

  double column_double(int index) const;
  std::int64_t column_int(int index) const;
  std::string column_text(int index) const;
  // A BLOB column's bytes, valid until the next step or reset; empty for NULL.
  std::span<const std::uint8_t> column_blob(int index) const;
  bool column_is_null(int index) const;
  // The column's value, or nothing when it is NULL.
  std::optional<double> column_optional_double(int index) const;
  std::optional<std::int64_t> column_optional_int(int index) const;

 private:
  Statement(sqlite3_stmt* s, sqlite3* db) : stmt_(s), db_(db) {}
  void check_bind(int rc, int index);
  sqlite3_stmt* stmt_ = nullptr;
  sqlite3* db_ = nullptr;
  std::optional<std::string> bind_error_;  // the first failed bind since the last reset
  bool step_failed_ = false;               // the last step's error was already returned
};

// A scoped transaction: rolled back when it goes out of scope uncommitted, so every
// early return leaves the database as it was.
class Transaction {
 public:
  // kImmediate takes the write lock at once, for a read-decide-write that another
  // connection must not interleave.
  enum Mode { kDeferred, kImmediate };
  explicit Transaction(Database& db) : db_(db) {}
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  ~Transaction();
  Result<void> begin(Mode mode = kDeferred);
  Result<void> commit();

 private:
  Database& db_;
  bool open_ = false;
};

}  // namespace staracc::store::sql
