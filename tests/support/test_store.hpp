// SPDX-License-Identifier: Apache-2.0
#pragma once
// Where a test's store lives, so that one test runs against either backend: an SQLite
// file by default, or, when STARACC_TEST_POSTGRES names the directory of a running
// throwaway cluster (tests/support/postgres_cluster.sh; ctest's pg.* tests set it),
// a PostgreSQL database of the test's own.

#include <filesystem>
#include <string>

namespace staracc::testing {

// True when the tests run against PostgreSQL.
bool testing_postgres();

// The --db location of the store `dir / name`: that SQLite path, or the URI of a
// PostgreSQL database made empty on the first call with this dir and name in this
// process and the same database on every later one (a test that reopens its store).
std::string store_location(const std::filesystem::path& dir, const std::string& name);

// A copy of the closed store at `from` as the store `dir / name` (store_location's):
// the file copied, or a PostgreSQL database made from `from` as its template.
std::string copy_store(const std::string& from, const std::filesystem::path& dir,
                       const std::string& name);

// The location copy_store(…, dir, name) makes, while nothing is there yet: for a test
// of a process that waits for its store to appear.
std::string absent_store_location(const std::filesystem::path& dir, const std::string& name);

// Runs SQL on a store behind its repositories' back (a test that breaks one): throws
// on an error.
void execute_sql(const std::string& location, const std::string& sql);

// The cluster's URI for the database `database` (PostgreSQL only).
std::string postgres_uri(const std::string& database);

}  // namespace staracc::testing
