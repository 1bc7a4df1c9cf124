// What the SQL layer's handles do the same on either backend (sql.hpp).

#include "sql.hpp"

#include "sql_backends.hpp"

namespace staracc::store::sql {

bool is_postgres_location(const std::string& location) {
  return location.starts_with("postgresql://") || location.starts_with("postgres://");
}

Result<Database> Database::open(const std::string& location) {
  auto backend = is_postgres_location(location) ? open_postgres(location) : open_sqlite(location);
  if (!backend) return Error{backend.error()};
  return Database(std::move(backend).value());
}

Result<Statement> Statement::prepare(const Database& db, const std::string& sql) {
  auto backend = db.backend().prepare(sql);
  if (!backend) return Error{backend.error()};
  return Statement(std::move(backend).value());
}

Result<void> Statement::run() {
  auto r = step();
  auto reset_result = reset();
  if (!r) return Error{r.error()};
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
