#pragma once
#include <vector>

#include "sql.hpp"

namespace staracc::store {

struct Migration {
  const char* name;  // "001_initial.sql": the number is the schema version it makes
  const char* sql;
};

// Every migration of a backend's dialect, in order of its number; both backends have
// the same numbers.
const std::vector<Migration>& migrations(sql::Dialect dialect);

}  // namespace staracc::store
