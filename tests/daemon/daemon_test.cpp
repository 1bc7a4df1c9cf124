// SPDX-License-Identifier: Apache-2.0
#include "staracc/daemon/daemon.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <thread>

#include "staracc/alerts/rules.hpp"

namespace staracc::daemon {
namespace {

class DaemonTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("staracc-daemon-" + std::to_string(getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    mission_ = mission::default_mission().value();
    config_.db = (dir_ / "d.db").string();
    // As serve's start does (prepare_store): the store made, the mission in it.
    ASSERT_TRUE(store::Store::open(config_.db, mission_).ok());
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path dir_;
  mission::MissionDictionary mission_;
  ServeConfig config_;
};

TEST_F(DaemonTest, ANewDaemonIsHealthyAndSaysSoInItsStatusAndMetrics) {
  Daemon d(config_, mission_, alerts::default_alert_config(mission_), "9.8.7");
  const api::ServiceHealth h = d.health();
  EXPECT_TRUE(h.failing.empty());
  EXPECT_TRUE(h.not_ready.empty());
  EXPECT_EQ(d.status_line(), "links: none; jobs queued: 0; alerts open: 0");
  const std::string m = d.metrics_text();
  EXPECT_NE(m.find("staracc_build_info{version=\"9.8.7\",mission=\"PuJiang-1\"} 1"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("staracc_jobs{state=\"queued\"} 0"), std::string::npos) << m;
  EXPECT_NE(m.find("staracc_health_failing 0"), std::string::npos) << m;
  // No orbit has a result: no figure, rather than a zero.
  EXPECT_EQ(m.find("staracc_orbit_figure_arcsec{"), std::string::npos) << m;
  EXPECT_TRUE(d.links().empty());
}

// A store that cannot be reached is an error of its kind for the API to answer (503),
// and the status line and /metrics say so instead of throwing.
TEST_F(DaemonTest, AStoreThatCannotBeOpenedIsAnErrorNotAnException) {
  ServeConfig gone = config_;
  gone.db = (dir_ / "gone" / "d.db").string();
  Daemon d(gone, mission_, alerts::default_alert_config(mission_), "1");
  const auto c = d.connection(false);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().find("d.db"), std::string::npos) << c.error();
  EXPECT_EQ(d.status_line(), "links: none; the store cannot be opened");
  const std::string m = d.metrics_text();
  EXPECT_NE(m.find("staracc_build_info"), std::string::npos);
  EXPECT_EQ(m.find("staracc_jobs{"), std::string::npos) << m;  // absent, not 0
}

// Each thread has its own connection to the store; the reads go to the replica the
// config names, the writes to the primary.
TEST_F(DaemonTest, EachThreadHasItsOwnConnectionAndReadsGoToTheReplica) {
  Daemon d(config_, mission_, alerts::default_alert_config(mission_), "1");
  store::Store* mine = d.connection(false).value();
  store::Store* other = nullptr;
  std::thread([&] { other = d.connection(false).value(); }).join();
  EXPECT_NE(mine, other);
  EXPECT_EQ(mine, d.connection(false).value());  // the same thread, the same connection
  ServeConfig replicated = config_;
  replicated.read_db = (dir_ / "replica.db").string();
  ASSERT_TRUE(store::Store::open(replicated.read_db, mission_).ok());
  Daemon r(replicated, mission_, alerts::default_alert_config(mission_), "1");
  EXPECT_NE(r.connection(false).value(), r.connection(true).value());
  const auto unknown = r.mission_store("No-Such-Mission", false);
  EXPECT_FALSE(unknown.ok());
}

// A reload swaps the rules whole; a round that took the old ones keeps them.
TEST_F(DaemonTest, AReloadSwapsTheRulesWholeAndARoundKeepsThoseItTook) {
  Daemon d(config_, mission_, alerts::default_alert_config(mission_), "1");
  const std::shared_ptr<const alerts::AlertEngine> round = d.alerts();
  alerts::AlertConfig changed = alerts::default_alert_config(mission_);
  for (alerts::Rule& rule : changed.rules) {
    if (rule.name == "nea") rule.enabled = false;
  }
  d.set_alerts(changed);
  EXPECT_FALSE(d.alert_rules().rule("nea")->enabled);
  EXPECT_TRUE(round->config().rule("nea")->enabled);
}

}  // namespace
}  // namespace staracc::daemon
