// SPDX-License-Identifier: Apache-2.0
// Migration 11 (docs/store.md, "Orbit identity"): a store of version 10, whose orbits,
// jobs and alerts were keyed by the orbit number, opens with an id for every orbit and
// its jobs and alerts pointing at the same orbits by id, on either backend.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "migrations.hpp"
#include "sql.hpp"
#include "staracc/store/store.hpp"
#include "test_store.hpp"

namespace staracc::store {
namespace {

// Version 10 with two orbits of PuJiang-1 (numbers 7 and 8, in that order of time, but
// 8 stored first), their jobs, and an alert from orbit 7 to 8 with an event at each: on
// SQLite, or on PostgreSQL for the pg. run (migrate() in store.cpp keeps its version in
// staracc_schema there).
void make_version_10_store(const std::string& location) {
  auto db = sql::Database::open(location).value();
  const bool postgres = db.dialect() == sql::Dialect::kPostgres;
  if (postgres) {
    ASSERT_TRUE(db.exec("CREATE TABLE staracc_schema (version bigint NOT NULL)").ok());
  }
  for (const Migration& m : migrations(db.dialect())) {
    if (std::atoi(m.name) > 10) break;
    ASSERT_TRUE(db.exec(m.sql).ok()) << m.name;
  }
  ASSERT_TRUE(
      db.exec(postgres ? "INSERT INTO staracc_schema VALUES (10)" : "PRAGMA user_version = 10")
          .ok());
  ASSERT_TRUE(
      db.exec("UPDATE mission SET name = 'PuJiang-1' WHERE id = 1; "
              "INSERT INTO orbit (mission_id, number, start, \"end\", first_arg_lat_deg, partial, "
              "complete, data_mark, changed_at) VALUES "
              "(1, 8, 1767231300, 1767237000, 0.1, 0, 1, 100, 5), "
              "(1, 7, 1767225600, 1767231300, 0.2, 0, 1, 90, 5); "
              "INSERT INTO job (mission_id, orbit, state, queued_at, runs, data_mark, result) "
              "VALUES (1, 8, 'done', '2026-12-19T00:00:00Z', 1, 100, '{\"eight\":1}'), "
              "(1, 7, 'done', '2026-12-19T00:00:00Z', 2, 90, '{\"seven\":1}'); "
              "INSERT INTO alert (id, mission_id, rule, subject, backfill, severity, state, "
              "opened_at, updated_at, first_orbit, last_orbit, last_value, peak_value, "
              "limit_value, count, message) VALUES (1, 1, 'nea', 'CCD z', 0, 'critical', "
              "'open', '2026-12-19T00:00:00Z', '2026-12-19T00:00:00Z', 7, 8, 50, 60, 35, 2, "
              "'over'); "
              "INSERT INTO alert_event (alert_id, at, kind, severity, orbit, value) VALUES "
              "(1, '2026-12-19T00:00:00Z', 'open', 'critical', 7, 50), "
              "(1, '2026-12-19T00:01:00Z', 'update', 'critical', 8, 60);")
          .ok());
}

TEST(OrbitIdentity, AVersion10StoreGetsAnIdPerOrbitAndKeepsItsJobsAndAlertsOnTheirOrbits) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("staracc-identity-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = testing::store_location(dir, "v10.db");
  EXPECT_EQ(path.rfind("postgresql:", 0) == 0, testing::testing_postgres()) << path;
  make_version_10_store(path);
  {
    auto s = Store::open(path, "PuJiang-1");
    ASSERT_TRUE(s.ok()) << s.error();
    EXPECT_EQ(s.value().schema_version(), 12);
    const auto orbits = s.value().orbits().all().value();
    ASSERT_EQ(orbits.size(), 2U);
    // Ids in time order: 7 is the first orbit, whatever order the rows were in.
    EXPECT_EQ(orbits[0].number, 7U);
    EXPECT_EQ(orbits[0].id, 1U);
    EXPECT_EQ(orbits[1].number, 8U);
    EXPECT_EQ(orbits[1].id, 2U);
    EXPECT_EQ(s.value().jobs().find(1).value()->result_json, "{\"seven\":1}");
    EXPECT_EQ(s.value().jobs().find(1).value()->runs, 2);
    EXPECT_EQ(s.value().jobs().find(2).value()->result_json, "{\"eight\":1}");
    const auto alert = s.value().alerts().find(1).value();
    ASSERT_TRUE(alert.has_value());
    EXPECT_EQ(alert->first_orbit, 1U);
    EXPECT_EQ(alert->first_orbit_number, 7U);
    EXPECT_EQ(alert->last_orbit, 2U);
    EXPECT_EQ(alert->last_orbit_number, 8U);
    const auto events = s.value().alerts().events(1).value();
    ASSERT_EQ(events.size(), 2U);
    EXPECT_EQ(events[0].orbit, 1U);
    EXPECT_EQ(events[0].orbit_number, 7U);
    EXPECT_EQ(events[1].orbit, 2U);
    EXPECT_TRUE(s.value().orbits().counter_events().value().empty());
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace staracc::store
