#pragma once
#include <vector>

namespace staracc::store {

struct Migration {
  const char* name;  // "001_initial.sql": the number is the schema version it makes
  const char* sql;
};

// Every migration, in order of its number.
const std::vector<Migration>& migrations();

}  // namespace staracc::store
