#pragma once
// The store's private state, shared by its source files.

#include <optional>

#include "sqlite.hpp"
#include "staracc/store/store.hpp"

namespace staracc::store {

struct Store::Impl {
  sql::Database db;
  int version = 0;
  // Statements of the API's hot path, prepared once per connection.
  std::optional<sql::Statement> orbit_by_number, job_by_orbit;
};

}  // namespace staracc::store
