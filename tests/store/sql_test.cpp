// SPDX-License-Identifier: Apache-2.0
// The SQL layer under the repositories, on SQLite or PostgreSQL (test_store.hpp):
// every return code is checked, and values come back as they went.

#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <limits>
#include <string>

#include "sql.hpp"
#include "test_store.hpp"

namespace staracc::store::sql {
namespace {

// An empty database of the test's own.
Database memory() {
  if (!staracc::testing::testing_postgres()) return Database::open(":memory:").value();
  const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
  return Database::open(
             staracc::testing::store_location("/sql-" + std::to_string(getpid()), test->name()))
      .value();
}

TEST(SqlLayer, ABindOutOfRangeIsTheNextStepsError) {
  Database db = memory();
  auto s = Statement::prepare(db, "SELECT ?1");
  ASSERT_TRUE(s.ok()) << s.error();
  s.value().bind(1, std::int64_t{7});
  s.value().bind(2, std::string("no such parameter"));
  const auto row = s.value().step();
  ASSERT_FALSE(row.ok());
  EXPECT_NE(row.error().find("cannot bind parameter 2"), std::string::npos) << row.error();
  // A reset clears it: the statement binds and runs again.
  ASSERT_TRUE(s.value().reset().ok());
  s.value().bind(1, std::int64_t{7});
  const auto seven = s.value().first_row([](const Statement& r) { return r.column_int(0); });
  ASSERT_TRUE(seven.ok()) << seven.error();
  EXPECT_EQ(seven.value(), 7);
}

TEST(SqlLayer, AFailedStepIsAnErrorOnceAndTheStatementRunsAgain) {
  Database db = memory();
  ASSERT_TRUE(db.exec("CREATE TABLE t (k INTEGER PRIMARY KEY)").ok());
  auto insert = Statement::prepare(db, "INSERT INTO t (k) VALUES (?1)");
  ASSERT_TRUE(insert.ok());
  insert.value().bind(1, std::int64_t{1});
  ASSERT_TRUE(insert.value().run().ok());
  insert.value().bind(1, std::int64_t{1});
  const auto again = insert.value().run();
  ASSERT_FALSE(again.ok());
  EXPECT_TRUE(again.error().find("UNIQUE") != std::string::npos ||  // SQLite
              again.error().find("unique") != std::string::npos)    // PostgreSQL
      << again.error();
  insert.value().bind(1, std::int64_t{2});
  EXPECT_TRUE(insert.value().run().ok());
}

TEST(SqlLayer, RowsAndAbsentRows) {
  Database db = memory();
  ASSERT_TRUE(db.exec("CREATE TABLE t (k INTEGER); INSERT INTO t VALUES (1), (2), (3)").ok());
  auto all = Statement::prepare(db, "SELECT k FROM t ORDER BY k");
  std::int64_t sum = 0;
  ASSERT_TRUE(all.value().each_row([&](const Statement& r) { sum += r.column_int(0); }).ok());
  EXPECT_EQ(sum, 6);
  auto none = Statement::prepare(db, "SELECT k FROM t WHERE k > 3");
  const auto row = none.value().first_row([](const Statement& r) { return r.column_int(0); });
  ASSERT_TRUE(row.ok());
  EXPECT_FALSE(row.value().has_value());
}

// The store's promise of bit-identical samples rests on this: a double goes in and
// comes out with the same bits, the extremes and the specials included.
TEST(SqlLayer, DoublesAndBlobsComeBackBitForBit) {
  Database db = memory();
  ASSERT_TRUE(db.exec("CREATE TABLE t (k INTEGER PRIMARY KEY, v DOUBLE PRECISION, b BYTEA)").ok());
  // Not -0.0: SQLite stores a REAL that is a whole number as an integer, so it comes
  // back +0.0 (the decoder makes no negative zeros: it scales integers).
  const double values[] = {0.1,
                           1.0 / 3.0,
                           1779235200.123456789,
                           std::numeric_limits<double>::denorm_min(),
                           std::numeric_limits<double>::max(),
                           std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity()};
  auto insert = Statement::prepare(db, "INSERT INTO t (k, v, b) VALUES (?1, ?2, ?3)");
  ASSERT_TRUE(insert.ok()) << insert.error();
  const std::uint8_t bytes[] = {0, 1, 0x5c, 0x27, 0xff};
  std::int64_t k = 0;
  for (double v : values) {
    insert.value().bind(1, k++);
    insert.value().bind(2, v);
    insert.value().bind(3, std::span<const std::uint8_t>(bytes));
    ASSERT_TRUE(insert.value().run().ok());
  }
  auto read = Statement::prepare(db, "SELECT v, b FROM t ORDER BY k");
  std::size_t i = 0;
  ASSERT_TRUE(read.value()
                  .each_row([&](const Statement& r) {
                    EXPECT_EQ(std::bit_cast<std::uint64_t>(r.column_double(0)),
                              std::bit_cast<std::uint64_t>(values[i]))
                        << values[i];
                    const auto b = r.column_blob(1);
                    EXPECT_TRUE(std::equal(b.begin(), b.end(), std::begin(bytes), std::end(bytes)));
                    ++i;
                  })
                  .ok());
  EXPECT_EQ(i, std::size(values));
}

// What the logs and the errors show of a URI: never its password.
TEST(SqlLayer, ALocationsPasswordIsNeverShown) {
  EXPECT_EQ(redacted("postgresql://ops:s3cret@db1:5432/staracc"),
            "postgresql://ops:***@db1:5432/staracc");
  EXPECT_EQ(redacted("postgresql://db1/staracc?user=ops&password=s3cret&sslmode=require"),
            "postgresql://db1/staracc?user=ops&password=***&sslmode=require");
  EXPECT_EQ(redacted("postgresql://ops@db1/staracc"), "postgresql://ops@db1/staracc");
  EXPECT_EQ(redacted("/var/lib/staracc/a:b@c.db"), "/var/lib/staracc/a:b@c.db");
  const auto unreachable = Database::open("postgresql://ops:s3cret@/nowhere?host=/nonexistent");
  ASSERT_FALSE(unreachable.ok());
  EXPECT_EQ(unreachable.error().find("s3cret"), std::string::npos) << unreachable.error();
}

}  // namespace
}  // namespace staracc::store::sql
