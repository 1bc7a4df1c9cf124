// The SQLite layer under the repositories: every return code is checked.

#include "sql.hpp"

#include <gtest/gtest.h>

#include <string>

namespace staracc::store::sql {
namespace {

Database memory() { return Database::open(":memory:").value(); }

TEST(Sqlite, ABindOutOfRangeIsTheNextStepsError) {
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

TEST(Sqlite, AFailedStepIsAnErrorOnceAndTheStatementRunsAgain) {
  Database db = memory();
  ASSERT_TRUE(db.exec("CREATE TABLE t (k INTEGER PRIMARY KEY)").ok());
  auto insert = Statement::prepare(db, "INSERT INTO t (k) VALUES (?1)");
  ASSERT_TRUE(insert.ok());
  insert.value().bind(1, std::int64_t{1});
  ASSERT_TRUE(insert.value().run().ok());
  insert.value().bind(1, std::int64_t{1});
  const auto again = insert.value().run();
  ASSERT_FALSE(again.ok());
  EXPECT_NE(again.error().find("UNIQUE"), std::string::npos) << again.error();
  insert.value().bind(1, std::int64_t{2});
  EXPECT_TRUE(insert.value().run().ok());
}

TEST(Sqlite, RowsAndAbsentRows) {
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

}  // namespace
}  // namespace staracc::store::sql
