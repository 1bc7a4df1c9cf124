// SPDX-License-Identifier: Apache-2.0
// What the SQL layer's handles do the same on either backend (sql.hpp).

#include "sql.hpp"

#include <array>
#include <charconv>
#include <cmath>

#include "sql_backends.hpp"

namespace staracc::store::sql {

bool is_postgres_location(const std::string& location) {
  return location.starts_with("postgresql://") || location.starts_with("postgres://");
}

std::string redacted(const std::string& location) {
  if (!is_postgres_location(location)) return location;
  std::string out = location;
  const std::size_t authority = out.find("://") + 3;
  const std::size_t at = out.find('@', authority);
  const std::size_t slash = out.find('/', authority);
  if (at != std::string::npos && (slash == std::string::npos || at < slash)) {
    const std::size_t colon = out.find(':', authority);
    if (colon != std::string::npos && colon < at) out.replace(colon + 1, at - colon - 1, "***");
  }
  for (std::size_t p = out.find("password="); p != std::string::npos;
       p = out.find("password=", p + 1)) {
    const std::size_t end = out.find('&', p);
    out.replace(p + 9, (end == std::string::npos ? out.size() : end) - p - 9, "***");
  }
  return out;
}

std::string double_text(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
  std::array<char, 32> b{};
  const auto r = std::to_chars(b.data(), b.data() + b.size(), v);
  return {b.data(), r.ptr};
}

Result<Database> Database::open(const std::string& location, bool create) {
  auto backend =
      is_postgres_location(location) ? open_postgres(location) : open_sqlite(location, create);
  if (!backend) return backend.failure();
  return Database(std::move(backend).value());
}

Result<Statement> Statement::prepare(const Database& db, const std::string& sql) {
  auto backend = db.backend().prepare(sql);
  if (!backend) return backend.failure();
  return Statement(std::move(backend).value());
}

Result<void> Statement::run() {
  auto r = step();
  auto reset_result = reset();
  if (!r) return r.failure();
  return reset_result;
}

Result<void> Transaction::begin(Mode mode) {
  auto r = db_.backend().begin(mode == kImmediate);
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
