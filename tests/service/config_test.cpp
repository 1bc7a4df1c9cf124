// The daemon's config file (service/src/config.cpp; docs/operations.md): every setting
// reaches the config, and a bad one names the file and the key.

#include "config.hpp"

#include <gtest/gtest.h>

namespace staracc::service {
namespace {

TEST(Config, EverySettingReachesTheConfig) {
  const auto c = parse_config(R"({
    // comments are allowed
    "db": "/var/lib/staracc/staracc.db", "mission": "m.json", "drop_dir": "/drop",
    "raw_dir": "/raw", "tokens_file": "/etc/staracc/tokens", "log_level": "debug",
    "listen": "0.0.0.0:8443", "tcp_listen": "0.0.0.0:7000", "udp_listen": "127.0.0.1:7001",
    "tcp_connect": ["10.0.0.1:5000", "10.0.0.2:5001"], "settle_s": 60, "workers": 3,
    "http_threads": 5, "tls": {"certificate": "c.pem", "key": "k.pem"},
    "alerts": {"backfill_age_s": 3600}, "cors_origins": ["https://grafana.example:3000", "*"],
    "create_dirs": true
  })",
                              "staracc.json");
  ASSERT_TRUE(c.ok()) << c.error();
  const ServeConfig& v = c.value();
  EXPECT_EQ(v.db, "/var/lib/staracc/staracc.db");
  EXPECT_EQ(v.mission, "m.json");
  EXPECT_EQ(v.drop_dir, "/drop");
  EXPECT_EQ(v.raw_dir, "/raw");
  EXPECT_EQ(v.tokens_file, "/etc/staracc/tokens");
  EXPECT_EQ(v.log_level, "debug");
  EXPECT_EQ(v.listen.host, "0.0.0.0");
  EXPECT_EQ(v.listen.port, 8443);
  ASSERT_TRUE(v.tcp_listen);
  EXPECT_EQ(v.tcp_listen->port, 7000);
  ASSERT_TRUE(v.udp_listen);
  EXPECT_EQ(v.udp_listen->host, "127.0.0.1");
  EXPECT_EQ(v.udp_listen->port, 7001);
  ASSERT_EQ(v.tcp_connect.size(), 2u);
  EXPECT_EQ(v.tcp_connect[1].host, "10.0.0.2");
  EXPECT_EQ(v.settle_s, 60);
  EXPECT_EQ(v.workers, 3u);
  EXPECT_EQ(v.http_threads, 5u);
  EXPECT_EQ(v.tls_certificate, "c.pem");
  EXPECT_EQ(v.tls_key, "k.pem");
  EXPECT_NE(v.alerts_json.find("backfill_age_s"), std::string::npos);
  EXPECT_TRUE(v.create_dirs);
  EXPECT_EQ(v.cors_origins, (std::vector<std::string>{"https://grafana.example:3000", "*"}));
  const auto with_path =
      parse_config(R"({"cors_origins": ["https://grafana.example/d/1"]})", "s.json");
  ASSERT_FALSE(with_path.ok());
  EXPECT_NE(with_path.error().find("cors_origins"), std::string::npos) << with_path.error();
}

TEST(Config, ABadSettingNamesTheFileAndTheKey) {
  const std::pair<const char*, const char*> cases[] = {
      {R"({"dbb": "x"})", "staracc.json: dbb: unknown setting"},
      {R"({"db": 3})", "staracc.json: db: must be a string"},
      {R"({"tcp_listen": "7000"})", "staracc.json: tcp_listen: '7000' is not HOST:PORT"},
      {R"({"tcp_connect": ["h:1", "h:99999"]})", "staracc.json: tcp_connect: 'h:99999' has no"},
      {R"({"workers": 65})", "staracc.json: workers: must be a whole number from 0 to 64"},
      {R"({"http_threads": 0})", "staracc.json: http_threads: must be a whole number from 1 to 64"},
      {R"({"tls": {"certificate": "c.pem"}})", "staracc.json: tls: needs both certificate and key"},
      {R"({"alerts": {"rules": {"nea": {"limit": "x"}}}})",
       "staracc.json: alerts.rules.nea.limit: must be a number"},
      {R"({"log_level": "loud"})", "staracc.json: log_level: must be debug, info, warning"},
      {R"({"token": "s3cret"})", "staracc.json: token: tokens are no longer given here"},
      {"[1]", "staracc.json: not a JSON object"},
  };
  for (const auto& [text, want] : cases) {
    const auto c = parse_config(text, "staracc.json");
    ASSERT_FALSE(c.ok()) << text;
    EXPECT_EQ(c.error().rfind(want, 0), 0u) << text << " gave " << c.error();
  }
}

}  // namespace
}  // namespace staracc::service
