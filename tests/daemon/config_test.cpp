// SPDX-License-Identifier: Apache-2.0
// The daemon's config file (lib/daemon/src/config.cpp; docs/operations.md): every setting
// reaches the config, and a bad one names the file and the key.

#include "staracc/daemon/config.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace staracc::daemon {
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
      {R"({"cors_origins": ["https://a.example\r\nX-Evil: 1"]})",
       "staracc.json: cors_origins[0]: must not hold control characters"},
      {R"({"alerts": {"webhooks": ["http://h:1/\nx"]}})",
       "staracc.json: alerts.webhooks[0]: must not hold control characters"},
      {R"({"drop_settle_s": -1})", "staracc.json: drop_settle_s: must be a number of seconds"},
  };
  for (const auto& [text, want] : cases) {
    const auto c = parse_config(text, "staracc.json");
    ASSERT_FALSE(c.ok()) << text;
    EXPECT_EQ(c.error().rfind(want, 0), 0u) << text << " gave " << c.error();
  }
}

TEST(Config, ThePathsAreCheckedBeforeAnythingIsMade) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("staracc-paths-" + std::to_string(getpid()));
  fs::create_directories(dir / "adir");
  std::ofstream(dir / "afile") << "x";
  auto refused = [](const ServeConfig& c) {
    const auto r = check_paths(c);
    return r.ok() ? std::string("(accepted)") : r.error();
  };
  ServeConfig c;
  c.db = (dir / "s.db").string();
  EXPECT_TRUE(check_paths(c).ok());
  EXPECT_FALSE(fs::exists(dir / "s.db"));  // checking makes nothing
  ServeConfig empty = c;
  empty.db = "";
  EXPECT_EQ(refused(empty).rfind("db: must name", 0), 0u) << refused(empty);
  ServeConfig directory = c;
  directory.db = (dir / "adir").string();
  EXPECT_NE(refused(directory).find("is a directory"), std::string::npos);
  ServeConfig nowhere = c;
  nowhere.db = (dir / "missing" / "s.db").string();
  EXPECT_NE(refused(nowhere).find("does not exist"), std::string::npos);
  ServeConfig drop_file = c;
  drop_file.drop_dir = (dir / "afile").string();
  EXPECT_NE(refused(drop_file).find("drop_dir: "), std::string::npos);
  ServeConfig drop_missing = c;
  drop_missing.drop_dir = (dir / "nodrop").string();
  EXPECT_NE(refused(drop_missing).find("--create-dirs"), std::string::npos);
  drop_missing.create_dirs = true;
  EXPECT_TRUE(check_paths(drop_missing).ok());
  ServeConfig postgres = c;
  postgres.db = "postgresql:///staracc";
  EXPECT_TRUE(check_paths(postgres).ok());
  fs::remove_all(dir);
}

TEST(Config, AnIpv6AddressMayBeInBrackets) {
  const auto bracketed = parse_endpoint("[::1]:8080", "listen");
  ASSERT_TRUE(bracketed.ok()) << bracketed.error();
  EXPECT_EQ(bracketed.value(), (Endpoint{"::1", 8080}));
  const auto bare = parse_endpoint("::1:8080", "listen");
  ASSERT_TRUE(bare.ok());
  EXPECT_EQ(bare.value(), (Endpoint{"::1", 8080}));
  EXPECT_FALSE(parse_endpoint("[::1]", "listen").ok());
}

}  // namespace
}  // namespace staracc::daemon
