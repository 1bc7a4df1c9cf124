// SPDX-License-Identifier: Apache-2.0
// What a config sets up beyond the store and the links, and what a reload may change
// (lib/daemon/src/settings.cpp; docs/operations.md, SIGHUP).

#include "staracc/daemon/settings.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>

namespace staracc::daemon {
namespace {

mission::MissionDictionary pujiang1() {
  auto m = mission::load_mission_or_default("");
  EXPECT_TRUE(m.ok()) << m.error();
  return std::move(m).value();
}

ServeConfig config_of(const std::string& text) {
  auto c = parse_config(text, "c.json");
  EXPECT_TRUE(c.ok()) << c.error();
  return c.ok() ? c.value() : ServeConfig{};
}

TEST(Settings, TheConfigsAlertsTokensOriginsAndLogSettingsReachTheSettings) {
  const auto tokens = std::filesystem::temp_directory_path() /
                      ("staracc-settings-tokens-" + std::to_string(getpid()));
  std::ofstream(tokens)
      << R"({"tokens": [{"name": "a", "role": "admin", "token": "0123456789abcdef"}],
                               "tokens_for_reads": true})";
  std::filesystem::permissions(
      tokens, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  const auto s =
      settings_of(config_of(R"({"log_level": "debug", "log_format": "json", "tokens_file": ")" +
                            tokens.string() +
                            R"(", "cors_origins": ["https://grafana.example"],
                    "alerts": {"webhooks": ["http://127.0.0.1:9/h"],
                               "rules": {"nea": {"enabled": false}}}})"),
                  pujiang1());
  std::filesystem::remove(tokens);
  ASSERT_TRUE(s.ok()) << s.error();
  EXPECT_EQ(s.value().log_level, Level::kDebug);
  EXPECT_EQ(s.value().log_format, LogFormat::kJson);
  EXPECT_EQ(s.value().api.access.tokens.size(), 1u);
  EXPECT_EQ(s.value().api.cors_origins, std::vector<std::string>{"https://grafana.example"});
  EXPECT_EQ(s.value().alerts.webhooks, std::vector<std::string>{"http://127.0.0.1:9/h"});
  ASSERT_NE(s.value().alerts.rule("nea"), nullptr);
  EXPECT_FALSE(s.value().alerts.rule("nea")->enabled);
  // Every default rule but the one turned off.
  const auto defaults = settings_of(ServeConfig{}, pujiang1());
  ASSERT_TRUE(defaults.ok());
  const std::string on = settings_summary(defaults.value());
  EXPECT_EQ(on.rfind(" alert rule(s) on, 0 webhook(s), read-only API"), on.find(' '));
  const std::size_t all = std::stoul(on), fewer = std::stoul(settings_summary(s.value()));
  EXPECT_EQ(fewer + 1, all);
  EXPECT_NE(settings_summary(s.value()).find("1 webhook(s), 1 token(s), reads need one too"),
            std::string::npos);
}

TEST(Settings, AProblemNamesItsKey) {
  // (load_config refuses this one too, naming the file.)
  ServeConfig bad_alerts;
  bad_alerts.alerts_json = R"({"rules": {"nea": {"limit": "high"}}})";
  const auto bad_rule = settings_of(bad_alerts, pujiang1());
  ASSERT_FALSE(bad_rule.ok());
  EXPECT_EQ(bad_rule.error().rfind("alerts.rules.nea.limit: must be a number", 0), 0u)
      << bad_rule.error();
  const auto no_tokens =
      settings_of(config_of(R"({"tokens_file": "/nonexistent/tokens.json"})"), pujiang1());
  ASSERT_FALSE(no_tokens.ok());
  EXPECT_EQ(no_tokens.error().rfind("tokens_file: ", 0), 0u) << no_tokens.error();
}

TEST(Settings, OnlyTheKeysARestartChangesAreNamedAsNeedingOne) {
  const ServeConfig running = config_of(R"({"tcp_listen": "0.0.0.0:7000"})");
  // What a reload changes needs no restart.
  EXPECT_TRUE(restart_only_changes(running,
                                   config_of(R"({"tcp_listen": "0.0.0.0:7000", "log_level": "debug",
                                         "tokens_file": "/t", "cors_origins": ["*"],
                                         "alerts": {"backfill_age_s": 60}})"))
                  .empty());
  EXPECT_EQ(restart_only_changes(running, config_of(R"({"tcp_listen": "0.0.0.0:7001",
                                                       "db": "other.db", "workers": 3,
                                                       "tls": {"certificate": "c", "key": "k"}})")),
            (std::vector<std::string>{"db", "tcp_listen", "workers", "tls"}));
  EXPECT_EQ(restart_only_changes(running, config_of(R"({"tcp_listen": "0.0.0.0:7000",
                                                       "tcp_connect": ["10.0.0.1:5000"],
                                                       "settle_s": 1, "mission": "m.json"})")),
            (std::vector<std::string>{"mission", "tcp_connect", "settle_s"}));
}

}  // namespace
}  // namespace staracc::daemon
