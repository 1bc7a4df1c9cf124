// SPDX-License-Identifier: Apache-2.0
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

// Opens the database at `location` and applies the migrations it lacks, as
// Store::open does, without taking a mission (staracc migrate copies them all):
// `version` the version reached. `create`: an SQLite file that is missing is made.
Result<sql::Database> open_upgraded(const std::string& location, bool create, int& version);

}  // namespace staracc::store
