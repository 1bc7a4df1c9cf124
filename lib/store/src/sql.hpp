// SPDX-License-Identifier: Apache-2.0
#pragma once
// A thin RAII layer over the two databases the store runs on, SQLite (embedded, the
// default) and PostgreSQL (libpq), in the manner of SQLiteCpp: the database, prepared
// statements and transactions close themselves, destructors never throw, and neither
// C header reaches the public headers. Internal to the store.
//
// The repositories write one SQL for both: the common part of SQLite 3.40 and
// PostgreSQL 15, with parameters numbered ?1, ?2… (PostgreSQL's backend renumbers them
// $1, $2…). Where the two must differ (the job claim's row locks, the schema), a
// repository asks dialect(); nothing of it reaches the public headers.

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>

#include "staracc/core/result.hpp"

namespace staracc::store::sql {

enum class Dialect : std::uint8_t { kSqlite, kPostgres };

// What a NULL parameter stands for. SQLite needs no type; PostgreSQL must know each
// parameter's, and cannot always tell it from the SQL ("?3 IS NULL OR id < ?3").
enum class NullOf : std::uint8_t { kAny, kInteger, kReal };

// What a column's value in the current row is.
enum class ValueKind : std::uint8_t { kNull, kInteger, kReal, kText, kBlob };

// "postgresql://…" or "postgres://…" (libpq's connection URIs): a PostgreSQL store;
// anything else is the path of an SQLite file.
bool is_postgres_location(const std::string& location);

// The location for messages and logs: a URI's password (user:PASSWORD@, or
// password=…) replaced by ***.
std::string redacted(const std::string& location);

// A double as PostgreSQL reads it, in its shortest text that reads back to the same
// bits (Infinity, -Infinity, NaN for the others).
std::string double_text(double v);

// What one backend does for a prepared statement (sqlite.cpp, postgres.cpp).
class StatementBackend {
 public:
  virtual ~StatementBackend() = default;
  virtual void bind(int index, double value) = 0;
  virtual void bind(int index, std::int64_t value) = 0;
  virtual void bind(int index, const std::string& value) = 0;
  virtual void bind_null(int index, NullOf type) = 0;
  virtual void bind(int index, std::span<const std::uint8_t> value) = 0;
  virtual Result<bool> step() = 0;
  virtual Result<void> reset() = 0;
  virtual double column_double(int index) const = 0;
  virtual std::int64_t column_int(int index) const = 0;
  virtual std::string column_text(int index) const = 0;
  virtual std::span<const std::uint8_t> column_blob(int index) const = 0;
  virtual bool column_is_null(int index) const = 0;
  virtual ValueKind column_kind(int index) const = 0;
  virtual int column_count() const = 0;
  virtual std::string column_name(int index) const = 0;
};

// What one backend does for a connection.
class ConnectionBackend {
 public:
  virtual ~ConnectionBackend() = default;
  virtual Dialect dialect() const = 0;
  virtual Result<void> exec(const std::string& sql) = 0;
  virtual int changes() const = 0;
  virtual Result<std::unique_ptr<StatementBackend>> prepare(const std::string& sql) = 0;
  // Starts a transaction; `exclusive` takes the store's one write lock at once.
  virtual Result<void> begin(bool exclusive) = 0;
  // PostgreSQL's COPY … FROM STDIN of `rows` in its text format (SQLite has none).
  virtual Result<void> copy_in(const std::string& copy_sql, std::string_view rows) = 0;
  // The connection is known to be lost (PostgreSQL's server went away): every call
  // fails until a new one is opened. Costs no round trip.
  virtual bool lost() const { return false; }
};

class Database {
 public:
  // An SQLite file (created when absent) or, for a postgresql:// URI, a PostgreSQL
  // database (which must exist).
  // `create`: an SQLite file that does not exist is made (a PostgreSQL database must
  // exist either way).
  static Result<Database> open(const std::string& location, bool create = true);
  Database(Database&& other) noexcept = default;
  Database& operator=(Database&& other) noexcept = default;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;
  ~Database() = default;

  Dialect dialect() const { return backend_->dialect(); }
  // Runs one or more statements that take no parameters and return no rows.
  Result<void> exec(const std::string& sql) { return backend_->exec(sql); }
  // Rows the last INSERT, UPDATE or DELETE changed.
  int changes() const { return backend_->changes(); }
  // PostgreSQL only: COPY … FROM STDIN of `rows`, tab-separated lines.
  Result<void> copy_in(const std::string& copy_sql, std::string_view rows) {
    return backend_->copy_in(copy_sql, rows);
  }
  ConnectionBackend& backend() const { return *backend_; }
  bool lost() const { return backend_->lost(); }

 private:
  explicit Database(std::unique_ptr<ConnectionBackend> backend) : backend_(std::move(backend)) {}
  std::unique_ptr<ConnectionBackend> backend_;
};

class Statement {
 public:
  static Result<Statement> prepare(const Database& db, const std::string& sql);
  Statement() = default;  // empty until a prepared one is moved in

  // Parameters are numbered from 1, as in SQL. A bind that fails is kept and returned
  // by the next step(), so that no return code goes unchecked and a call site binds
  // without a check per line. A reset clears every parameter.
  void bind(int index, double value) { backend_->bind(index, value); }
  void bind(int index, std::int64_t value) { backend_->bind(index, value); }
  void bind(int index, const std::string& value) { backend_->bind(index, value); }
  void bind_null(int index) { backend_->bind_null(index, NullOf::kAny); }
  // A BLOB, copied (the bytes need not outlive the call).
  void bind(int index, std::span<const std::uint8_t> value) { backend_->bind(index, value); }
  void bind(int index, std::optional<double> value) {
    value ? bind(index, *value) : backend_->bind_null(index, NullOf::kReal);
  }
  void bind(int index, std::optional<std::int64_t> value) {
    value ? bind(index, *value) : backend_->bind_null(index, NullOf::kInteger);
  }

  // One step: true when a row is ready, false when done; an error is a message.
  Result<bool> step() { return backend_->step(); }
  // Ready to bind and run again. An error here is one that step() did not report.
  Result<void> reset() { return backend_->reset(); }

  // Runs a statement that returns no rows (or whose rows are not wanted), then resets it.
  Result<void> run();
  // Calls `each(*this)` for every row, then resets it.
  template <class Each>
  Result<void> each_row(Each&& each) {
    while (true) {
      auto row = step();
      if (!row) {
        (void)reset();
        return row.failure();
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
      return row.failure();
    }
    std::optional<T> out;
    if (row.value()) out = of(static_cast<const Statement&>(*this));
    if (auto r = reset(); !r) return r.failure();
    return out;
  }

  double column_double(int index) const { return backend_->column_double(index); }
  std::int64_t column_int(int index) const { return backend_->column_int(index); }
  std::string column_text(int index) const { return backend_->column_text(index); }
  // A BLOB column's bytes, valid until the next step or reset; empty for NULL.
  std::span<const std::uint8_t> column_blob(int index) const {
    return backend_->column_blob(index);
  }
  bool column_is_null(int index) const { return backend_->column_is_null(index); }
  ValueKind column_kind(int index) const { return backend_->column_kind(index); }
  int column_count() const { return backend_->column_count(); }
  std::string column_name(int index) const { return backend_->column_name(index); }
  // The column's value, or nothing when it is NULL.
  std::optional<double> column_optional_double(int index) const {
    return column_is_null(index) ? std::nullopt : std::optional<double>(column_double(index));
  }
  std::optional<std::int64_t> column_optional_int(int index) const {
    return column_is_null(index) ? std::nullopt : std::optional<std::int64_t>(column_int(index));
  }

 private:
  explicit Statement(std::unique_ptr<StatementBackend> backend) : backend_(std::move(backend)) {}
  std::unique_ptr<StatementBackend> backend_;
};

// A scoped transaction: rolled back when it goes out of scope uncommitted, so every
// early return leaves the database as it was.
class Transaction {
 public:
  // kImmediate takes the store's write lock at once, for a read-decide-write that
  // another connection must not interleave: SQLite's BEGIN IMMEDIATE, and on
  // PostgreSQL a transaction-scoped advisory lock that every such transaction takes,
  // so that the store's writers take turns on both backends alike.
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
