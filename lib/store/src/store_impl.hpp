#pragma once
// The store's private state, shared by its source files.

#include <optional>
#include <string>

#include "sqlite.hpp"
#include "staracc/core/time.hpp"
#include "staracc/store/store.hpp"

namespace staracc::store {

struct Store::Impl {
  sql::Database db;
  int version = 0;
  // Statements of the API's hot path, prepared once per connection.
  std::optional<sql::Statement> orbit_by_number, job_by_orbit;
};

// The wall clock as ISO 8601 UTC, for the store's *_at columns.
inline std::string now_iso() { return format_iso8601(unix_now()); }

// Runs a statement that returns no rows and makes it ready to run again.
inline Result<bool> run_once(sql::Statement& s) {
  auto r = s.step();
  s.reset();
  return r;
}

// An orbit row in the column order of kOrbitColumns.
inline constexpr const char* kOrbitColumns =
    "number, start, end, first_arg_lat_deg, partial, complete, data_mark, changed_at";
OrbitRecord orbit_of(const sql::Statement& s);

}  // namespace staracc::store
