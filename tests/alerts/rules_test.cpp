// SPDX-License-Identifier: Apache-2.0
#include "staracc/alerts/rules.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "staracc/analysis/catalogue.hpp"

namespace staracc::alerts {
namespace {

class Rules : public ::testing::Test {
 protected:
  void SetUp() override { config_ = default_alert_config(mission::default_mission().value()); }
  const Threshold& t(const std::string& rule, const std::string& axis = "") {
    const Rule* r = config_.rule(rule);
    EXPECT_NE(r, nullptr) << rule;
    return *r->threshold(axis);
  }
  AlertConfig config_;
};

TEST_F(Rules, DefaultsComeFromTheMissionDictionary) {
  // ICD §5: NEA 5/5/35, LSFE 4/4/30, mounting temperature −15 … +5 °C.
  EXPECT_EQ(t("nea", "x").limit, 5);
  EXPECT_EQ(t("nea", "z").limit, 35);
  EXPECT_EQ(t("nea_white", "y").limit, 5);
  EXPECT_EQ(t("lsfe", "z").limit, 30);
  EXPECT_EQ(t("lsfe_corrected", "z").limit, 30);
  EXPECT_NEAR(t("total", "x").limit, std::hypot(5, 4), 1e-12);
  EXPECT_EQ(t("mount_temp_high").limit, 5);
  EXPECT_EQ(t("mount_temp_low").limit, -15);
  EXPECT_EQ(config_.rule("mount_temp_low")->direction, Direction::kBelow);
  // The rules beyond the paper are there, with the paper's limits, and off.
  EXPECT_EQ(t("nea_detrended", "z").limit, 35);
  EXPECT_NEAR(t("full_band", "z").limit, std::hypot(35, 30), 1e-12);
  EXPECT_FALSE(config_.rule("nea_detrended")->enabled);
  EXPECT_FALSE(config_.rule("full_band")->enabled);
  EXPECT_TRUE(config_.rule("nea")->enabled);
  // Every default has its clear value inside its limit: a value at the limit cannot flap.
  for (const Rule& r : config_.rules) {
    for (const auto& [axis, th] : r.thresholds) {
      if (r.direction == Direction::kAbove) {
        EXPECT_LE(th.clear, th.limit) << r.name;
        if (th.critical) {
          EXPECT_GT(*th.critical, th.limit) << r.name;
        }
      } else {
        EXPECT_GE(th.clear, th.limit) << r.name;
      }
    }
  }
  EXPECT_EQ(config_.rule("nea")->persistence, 2);
  EXPECT_TRUE(config_.webhooks.empty());
  EXPECT_FALSE(config_.push_backfill);
}

// Every figure of the catalogue that names a rule has it, described as the figure is,
// on or off as the catalogue says; each unit's rules on by default come first.
TEST_F(Rules, EachRuleOfAFigureIsTheCataloguesEntry) {
  for (const analysis::Figure& f : analysis::figures()) {
    if (f.rule.empty()) continue;
    const Rule* r = config_.rule(std::string(f.rule));
    ASSERT_NE(r, nullptr) << f.name;
    EXPECT_EQ(r->description, f.description);
    EXPECT_EQ(r->enabled, f.rule_enabled) << f.name;
    EXPECT_EQ(r->value_unit, f.unit) << f.name;
    EXPECT_EQ(r->thresholds.size(), f.per_axis ? 3u : 1u) << f.name;
  }
  std::vector<std::string> order;
  for (const Rule& r : config_.rules) order.push_back(r.name);
  order.resize(8);
  EXPECT_EQ(order,
            (std::vector<std::string>{"nea", "nea_white", "total", "lsfe_corrected",
                                      "nea_detrended", "lsfe", "full_band", "angle_3sigma"}));
  EXPECT_EQ(t("angle_3sigma").limit,
            mission::default_mission().value().constants.angle_3sigma_limit_arcsec);
}

TEST_F(Rules, TheConfigOverridesARuleAndKeepsItsProportions) {
  ASSERT_TRUE(apply_alert_config(R"({
    "webhooks": ["http://127.0.0.1:9/hook"], "push_backfill": true, "backfill_age_s": 3600,
    "delivery": {"console_url": "https://ops.example:8443/"},
    "rules": {"nea": {"limit": {"x": 10, "y": 10, "z": 70}, "severity": "critical", "persistence": 3},
              "data_gap": {"limit": 120, "clear": 100, "critical": 600},
              "lsfe": {"enabled": false}}})",
                                 config_));
  EXPECT_EQ(config_.webhooks.size(), 1u);
  EXPECT_EQ(config_.delivery.console_url, "https://ops.example:8443");  // no trailing slash
  EXPECT_TRUE(config_.push_backfill);
  EXPECT_EQ(config_.backfill_age_s, 3600);
  EXPECT_EQ(t("nea", "x").limit, 10);
  EXPECT_DOUBLE_EQ(t("nea", "x").clear, 9);  // the default 0.9 of the limit
  EXPECT_DOUBLE_EQ(*t("nea", "z").critical, 140);
  EXPECT_EQ(config_.rule("nea")->severity, Severity::kCritical);
  EXPECT_EQ(config_.rule("nea")->persistence, 3);
  EXPECT_EQ(t("data_gap").clear, 100);
  EXPECT_EQ(*t("data_gap").critical, 600);
  EXPECT_FALSE(config_.rule("lsfe")->enabled);
}

TEST_F(Rules, BadSettingsAreRefusedWithTheKeyNamed) {
  auto error_of = [&](const std::string& text) {
    AlertConfig c = config_;
    auto r = apply_alert_config(text, c);
    return r ? std::string("accepted") : r.error();
  };
  EXPECT_EQ(error_of(R"({"rules": {"nea": {"limit": {"x": 5}}}})"),
            "alerts.rules.nea.limit: must give x, y and z");
  EXPECT_EQ(error_of(R"({"rules": {"nope": {}}})"),
            "alerts.rules.nope: no such rule (see docs/alerts.md)");
  EXPECT_EQ(error_of(R"({"rules": {"data_gap": {"clear": 90}}})"),
            "alerts.rules.data_gap: clear must be at or below the limit");
  EXPECT_EQ(error_of(R"({"rules": {"valid_share": {"limit": 0.9, "clear": 0.8}}})"),
            "alerts.rules.valid_share: clear must be at or above the limit");
  EXPECT_EQ(error_of(R"({"rules": {"nea": {"persistence": 5000000000}}})"),
            "alerts.rules.nea.persistence: must be a whole number of evaluations from 1 to 1000");
  EXPECT_EQ(error_of(R"({"rules": {"nea": {"persistence": 0}}})"),
            "alerts.rules.nea.persistence: must be a whole number of evaluations from 1 to 1000");
  EXPECT_EQ(
      error_of(R"({"webhooks": ["https://example.org/x"]})"),
      "alerts.webhooks: each must be an http://host:port/path URL string (put TLS in a relay)");
  EXPECT_EQ(error_of(R"({"colour": 1})"), "alerts.colour: unknown setting");
  EXPECT_EQ(error_of(R"({"delivery": {"retry_base_s": 0}})"),
            "alerts.delivery.retry_base_s: must be a number of seconds above 0");
  EXPECT_EQ(error_of(R"({"delivery": {"console_url": "ops.example"}})"),
            "alerts.delivery.console_url: must be an http:// or https:// URL");
}

}  // namespace
}  // namespace staracc::alerts

namespace staracc::alerts {
namespace {

// Each figure with an interval is decided on it by default (docs/alerts.md, "Deciding on
// the interval"); a rule's "decide" goes back to the value.
TEST(RuleDecision, IsTheIntervalForFiguresThatHaveOneAndTheConfigsOtherwise) {
  AlertConfig c = default_alert_config(mission::default_mission().value());
  EXPECT_EQ(c.rule("nea")->decide, Decision::kInterval);
  EXPECT_EQ(c.rule("lsfe_corrected")->decide, Decision::kInterval);
  EXPECT_EQ(c.rule("angle_3sigma")->decide, Decision::kInterval);
  EXPECT_EQ(c.rule("full_band")->decide, Decision::kValue);  // no interval yet
  EXPECT_EQ(c.rule("data_gap")->decide, Decision::kValue);
  ASSERT_TRUE(apply_alert_config(R"({"rules": {"nea": {"decide": "value"}}})", c));
  EXPECT_EQ(c.rule("nea")->decide, Decision::kValue);
  const auto bad = apply_alert_config(R"({"rules": {"total": {"decide": "lower"}}})", c);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error(), "alerts.rules.total.decide: must be \"interval\" or \"value\"");
}

}  // namespace
}  // namespace staracc::alerts
