// SPDX-License-Identifier: Apache-2.0
// The PostgreSQL backend of the SQL layer (sql.hpp), over libpq.
//
// Values travel as text both ways, except BLOBs (bytea), which are bound in binary.
// A double goes out in its shortest form that reads back to the same bits, and
// comes back so with extra_float_digits = 3: a sample stored in PostgreSQL is the
// decoder's double bit for bit, as in SQLite.
//
// Statements are prepared on the server on first use, once per text and parameter
// types, and kept for the connection (at most kKeptStatements; the least recently
// used goes first): a repository that prepares a statement per call, as it may on
// SQLite, costs a round trip per call here and not two.

#include <libpq-fe.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <list>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "sql.hpp"
#include "sql_backends.hpp"

namespace staracc::store::sql {
namespace {

// PostgreSQL's type OIDs (catalog/pg_type.h, which libpq-dev does not ship).
constexpr Oid kUnknownOid = 0, kByteaOid = 17, kInt8Oid = 20, kTextOid = 25, kFloat8Oid = 701;

// The key of the advisory lock every kImmediate transaction takes ("StarAcc").
constexpr std::int64_t kWriteLockKey = 0x53746172416363;
constexpr std::size_t kKeptStatements = 512;

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

// ?1, ?2… outside quoted text and names become $1, $2…; `count` is the highest number.
std::string dollar_parameters(const std::string& sql, int& count) {
  std::string out;
  out.reserve(sql.size());
  count = 0;
  char quote = 0;
  for (std::size_t i = 0; i < sql.size(); ++i) {
    const char c = sql[i];
    if (quote != 0) {
      if (c == quote) quote = 0;
      out += c;
      continue;
    }
    if (c == '\'' || c == '"') {
      quote = c;
    } else if (c == '?' && i + 1 < sql.size() &&
               std::isdigit(static_cast<unsigned char>(sql[i + 1]))) {
      std::size_t j = i + 1;
      int n = 0;
      while (j < sql.size() && std::isdigit(static_cast<unsigned char>(sql[j]))) {
        n = n * 10 + (sql[j] - '0');
        ++j;
      }
      count = std::max(count, n);
      out += '$';
      out.append(sql, i + 1, j - i - 1);
      i = j - 1;
      continue;
    }
    out += c;
  }
  return out;
}

class PostgresConnection;

class PostgresStatement final : public StatementBackend {
 public:
  PostgresStatement(PostgresConnection& c, std::string text, int parameters)
      : connection_(c),
        text_(std::move(text)),
        values_(static_cast<std::size_t>(parameters)),
        types_(static_cast<std::size_t>(parameters), kUnknownOid),
        formats_(static_cast<std::size_t>(parameters), 0) {}
  PostgresStatement(const PostgresStatement&) = delete;
  PostgresStatement& operator=(const PostgresStatement&) = delete;
  ~PostgresStatement() override { PQclear(result_); }

  void bind(int i, double v) override { set(i, double_text(v), kFloat8Oid, 0); }
  void bind(int i, std::int64_t v) override { set(i, std::to_string(v), kInt8Oid, 0); }
  void bind(int i, const std::string& v) override { set(i, v, kTextOid, 0); }
  void bind_null(int i, NullOf type) override {
    if (!in_range(i)) return;
    values_[static_cast<std::size_t>(i - 1)].reset();
    types_[static_cast<std::size_t>(i - 1)] = type == NullOf::kInteger ? kInt8Oid
                                              : type == NullOf::kReal  ? kFloat8Oid
                                                                       : kUnknownOid;
  }
  void bind(int i, std::span<const std::uint8_t> v) override {
    set(i, std::string(reinterpret_cast<const char*>(v.data()), v.size()), kByteaOid, 1);
  }

  Result<bool> step() override;
  Result<void> reset() override {
    PQclear(result_);
    result_ = nullptr;
    row_ = -1;
    bind_error_.reset();
    std::fill(values_.begin(), values_.end(), std::nullopt);
    std::fill(types_.begin(), types_.end(), kUnknownOid);
    std::fill(formats_.begin(), formats_.end(), 0);
    return {};
  }

  double column_double(int i) const override {
    const char* v = value(i);
    double out = 0;
    std::from_chars(v, v + std::strlen(v), out);
    return out;
  }
  std::int64_t column_int(int i) const override {
    const char* v = value(i);
    if (v[0] == 't' || v[0] == 'f') return v[0] == 't' ? 1 : 0;  // a boolean
    std::int64_t out = 0;
    const auto end = v + std::strlen(v);
    const auto r = std::from_chars(v, end, out);
    if (r.ptr != end && *r.ptr == '.') {  // a numeric: sum() of integers is one
      double d = 0;
      std::from_chars(v, end, d);
      out = static_cast<std::int64_t>(d);
    }
    return out;
  }
  std::string column_text(int i) const override { return value(i); }
  std::span<const std::uint8_t> column_blob(int i) const override;
  bool column_is_null(int i) const override {
    return result_ == nullptr || PQgetisnull(result_, row_, i) != 0;
  }
  ValueKind column_kind(int i) const override {
    if (column_is_null(i)) return ValueKind::kNull;
    switch (PQftype(result_, i)) {
      case kInt8Oid:
      case 21:  // int2
      case 23:  // int4
        return ValueKind::kInteger;
      case kFloat8Oid:
      case 700:   // float4
      case 1700:  // numeric
        return ValueKind::kReal;
      case kByteaOid:
        return ValueKind::kBlob;
      default:
        return ValueKind::kText;
    }
  }
  int column_count() const override { return result_ == nullptr ? 0 : PQnfields(result_); }
  std::string column_name(int i) const override {
    const char* name = result_ == nullptr ? nullptr : PQfname(result_, i);
    return name != nullptr ? name : "";
  }

 private:
  bool in_range(int i) {
    if (i >= 1 && i <= static_cast<int>(values_.size())) return true;
    if (!bind_error_) {
      bind_error_ = "cannot bind parameter " + std::to_string(i) + ": the statement has " +
                    std::to_string(values_.size());
    }
    return false;
  }
  void set(int i, std::string v, Oid type, int format) {
    if (!in_range(i)) return;
    const auto k = static_cast<std::size_t>(i - 1);
    values_[k] = std::move(v);
    types_[k] = type;
    formats_[k] = format;
  }
  const char* value(int i) const {
    return result_ != nullptr && row_ >= 0 ? PQgetvalue(result_, row_, i) : "";
  }

  PostgresConnection& connection_;
  std::string text_;
  std::vector<std::optional<std::string>> values_;
  std::vector<Oid> types_;
  std::vector<int> formats_;
  std::optional<std::string> bind_error_;
  PGresult* result_ = nullptr;
  int row_ = -1;
  mutable std::map<int, std::vector<std::uint8_t>> blobs_;  // decoded bytea of this row
};

class PostgresConnection final : public ConnectionBackend {
 public:
  explicit PostgresConnection(PGconn* c) : conn_(c) {}
  PostgresConnection(const PostgresConnection&) = delete;
  PostgresConnection& operator=(const PostgresConnection&) = delete;
  ~PostgresConnection() override { PQfinish(conn_); }

  Dialect dialect() const override { return Dialect::kPostgres; }

  Result<void> exec(const std::string& sql) override {
    PGresult* r = PQexec(conn_, sql.c_str());
    const auto status = PQresultStatus(r);
    std::string error;
    ErrorKind kind = ErrorKind::kFailed;
    if (status == PGRES_EMPTY_QUERY) {
      // Only comments: a migration that PostgreSQL's schema had from the start.
    } else if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) {
      error = error_of(r);
      kind = kind_of(r);
    } else if (sql == "COMMIT" && std::strcmp(PQcmdStatus(r), "ROLLBACK") == 0) {
      // A statement of the transaction failed, so PostgreSQL rolled it back.
      error = "the transaction was rolled back after an error";
    } else {
      note_changes(r);
    }
    PQclear(r);
    if (!error.empty()) return make_error(kind, error);
    return {};
  }

  int changes() const override { return changes_; }
  bool lost() const override { return PQstatus(conn_) == CONNECTION_BAD; }

  Result<std::unique_ptr<StatementBackend>> prepare(const std::string& sql) override {
    int parameters = 0;
    std::string text = dollar_parameters(sql, parameters);
    return std::unique_ptr<StatementBackend>(
        std::make_unique<PostgresStatement>(*this, std::move(text), parameters));
  }

  Result<void> begin(bool exclusive) override {
    if (auto r = exec("BEGIN"); !r) return r;
    if (!exclusive) return {};
    auto r = exec("SELECT pg_advisory_xact_lock(" + std::to_string(kWriteLockKey) + ")");
    if (!r) (void)exec("ROLLBACK");
    return r;
  }

  Result<void> copy_in(const std::string& copy_sql, std::string_view rows) override {
    PGresult* r = PQexec(conn_, copy_sql.c_str());
    const bool ready = PQresultStatus(r) == PGRES_COPY_IN;
    std::string error = ready ? "" : trimmed(PQresultErrorMessage(r));
    PQclear(r);
    if (!ready)
      return make_error(
          PQstatus(conn_) == CONNECTION_BAD ? ErrorKind::kUnavailable : ErrorKind::kFailed,
          copy_sql + ": " + error);
    // In pieces of 1 MiB: libpq buffers what it cannot send at once.
    constexpr std::size_t kPiece = 1 << 20;
    bool sent = true;
    for (std::size_t at = 0; at < rows.size() && sent; at += kPiece) {
      const auto piece = rows.substr(at, kPiece);
      sent = PQputCopyData(conn_, piece.data(), static_cast<int>(piece.size())) == 1;
    }
    if (PQputCopyEnd(conn_, sent ? nullptr : "the rows could not be sent") != 1) sent = false;
    while ((r = PQgetResult(conn_)) != nullptr) {
      if (PQresultStatus(r) != PGRES_COMMAND_OK && error.empty())
        error = trimmed(PQresultErrorMessage(r));
      PQclear(r);
    }
    if (!sent && error.empty()) error = trimmed(PQerrorMessage(conn_));
    if (!error.empty())
      return make_error(
          PQstatus(conn_) == CONNECTION_BAD ? ErrorKind::kUnavailable : ErrorKind::kFailed,
          copy_sql + ": " + error);
    return {};
  }

  // Runs a prepared statement, preparing it first when this connection has not: the
  // result (the caller clears it) or an error.
  Result<PGresult*> execute(const std::string& text, const std::vector<Oid>& types,
                            const std::vector<const char*>& values, const std::vector<int>& lengths,
                            const std::vector<int>& formats) {
    auto name = prepared(text, types);
    if (!name) return name.failure();
    PGresult* r = PQexecPrepared(conn_, name.value().c_str(), static_cast<int>(values.size()),
                                 values.data(), lengths.data(), formats.data(), 0);
    const auto status = PQresultStatus(r);
    if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) {
      std::string error = error_of(r);
      const ErrorKind kind = kind_of(r);
      PQclear(r);
      return make_error(kind, error);
    }
    note_changes(r);
    return r;
  }

 private:
  // The error of a result, or of the connection when there is no result.
  std::string error_of(const PGresult* r) const {
    return trimmed(r != nullptr ? PQresultErrorMessage(r) : PQerrorMessage(conn_));
  }

 public:
  // The kind of a failed result (result.hpp's ErrorKind) by its SQLSTATE (PostgreSQL's
  // Appendix A), or by the connection's state when the server never answered.
  ErrorKind kind_of(const PGresult* r) const {
    if (PQstatus(conn_) == CONNECTION_BAD) return ErrorKind::kUnavailable;
    const char* code = r != nullptr ? PQresultErrorField(r, PG_DIAG_SQLSTATE) : nullptr;
    if (code == nullptr) return ErrorKind::kUnavailable;  // no answer: the link broke
    const std::string_view state(code);
    if (state.starts_with("08") ||  // connection exception
        state.starts_with("53") ||  // insufficient resources: disk full, out of memory
        state.starts_with("57P") || state == "25006")  // shut down, read-only transaction
      return ErrorKind::kUnavailable;
    if (state == "55P03" || state == "40001" || state == "40P01")  // lock, serialization
      return ErrorKind::kBusy;
    if (state == "XX001" || state == "XX002") return ErrorKind::kCorrupt;  // data, index
    return ErrorKind::kFailed;
  }

 private:
  // changes(): the rows an INSERT, UPDATE or DELETE changed (a SELECT changes none).
  void note_changes(PGresult* r) {
    if (std::strncmp(PQcmdStatus(r), "SELECT", 6) != 0) changes_ = std::atoi(PQcmdTuples(r));
  }

  Result<std::string> prepared(const std::string& text, const std::vector<Oid>& types) {
    std::string key = text;
    key += '\0';
    for (Oid t : types) key += std::to_string(t) + ",";
    if (auto it = kept_.find(key); it != kept_.end()) {
      recent_.splice(recent_.begin(), recent_, it->second.second);
      return it->second.first;
    }
    if (kept_.size() >= kKeptStatements) {
      auto oldest = kept_.find(recent_.back());
      (void)exec("DEALLOCATE " + oldest->second.first);
      kept_.erase(oldest);
      recent_.pop_back();
    }
    std::string name = "staracc_" + std::to_string(++prepared_count_);
    PGresult* r =
        PQprepare(conn_, name.c_str(), text.c_str(), static_cast<int>(types.size()), types.data());
    const bool ok = PQresultStatus(r) == PGRES_COMMAND_OK;
    std::string error = ok ? "" : error_of(r);
    const ErrorKind kind = ok ? ErrorKind::kFailed : kind_of(r);
    PQclear(r);
    if (!ok) return make_error(kind, "cannot prepare '" + text + "': " + error);
    recent_.push_front(key);
    kept_.emplace(key, std::pair{name, recent_.begin()});
    return name;
  }

  PGconn* conn_ = nullptr;
  int changes_ = 0;
  std::uint64_t prepared_count_ = 0;
  // text and parameter types → the server's statement name, and its place in recent_
  std::map<std::string, std::pair<std::string, std::list<std::string>::iterator>> kept_;
  std::list<std::string> recent_;  // keys, most recently used first
};

Result<bool> PostgresStatement::step() {
  if (bind_error_) return make_error(*bind_error_);
  if (result_ == nullptr) {
    std::vector<const char*> values(values_.size());
    std::vector<int> lengths(values_.size());
    for (std::size_t k = 0; k < values_.size(); ++k) {
      values[k] = values_[k] ? values_[k]->data() : nullptr;
      lengths[k] = values_[k] ? static_cast<int>(values_[k]->size()) : 0;
    }
    auto r = connection_.execute(text_, types_, values, lengths, formats_);
    if (!r) return r.failure();
    result_ = r.value();
    row_ = -1;
  }
  blobs_.clear();
  if (row_ + 1 >= PQntuples(result_)) return false;
  ++row_;
  return true;
}

std::span<const std::uint8_t> PostgresStatement::column_blob(int i) const {
  if (column_is_null(i)) return {};
  auto& bytes = blobs_[i];
  if (bytes.empty()) {
    std::size_t n = 0;
    unsigned char* raw =
        PQunescapeBytea(reinterpret_cast<const unsigned char*>(PQgetvalue(result_, row_, i)), &n);
    if (raw == nullptr) return {};
    bytes.assign(raw, raw + n);
    PQfreemem(raw);
  }
  return bytes;
}

}  // namespace

Result<std::unique_ptr<ConnectionBackend>> open_postgres(const std::string& uri) {
  PGconn* c = PQconnectdb(uri.c_str());
  if (c == nullptr) return make_error(redacted(uri) + ": cannot connect: out of memory");
  if (PQstatus(c) != CONNECTION_OK) {
    std::string error = trimmed(PQerrorMessage(c));
    PQfinish(c);
    return make_error(ErrorKind::kUnavailable, redacted(uri) + ": cannot connect: " + error);
  }
  // Notices (a CREATE … IF NOT EXISTS that found it) are not errors: not on stderr.
  PQsetNoticeProcessor(
      c, [](void*, const char*) {}, nullptr);
  auto connection = std::make_unique<PostgresConnection>(c);
  // A lock held elsewhere is waited for 5 s and then an error, as SQLite's busy wait
  // (sqlite.cpp): a writer that hangs shows as an error, not as a store that hangs.
  if (auto r = connection->exec("SET extra_float_digits = 3; SET client_min_messages = warning; "
                                "SET lock_timeout = '5s'");
      !r) {
    return r.failure().in(redacted(uri) + ": ");
  }
  return std::unique_ptr<ConnectionBackend>(std::move(connection));
}

}  // namespace staracc::store::sql
