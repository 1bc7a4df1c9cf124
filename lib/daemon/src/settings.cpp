// SPDX-License-Identifier: Apache-2.0
#include "staracc/daemon/settings.hpp"

#include "staracc/api/auth.hpp"

namespace staracc::daemon {
Result<Settings> settings_of(const ServeConfig& config, const mission::MissionDictionary& mission) {
  Settings s;
  s.alerts = alerts::default_alert_config(mission);
  if (!config.alerts_json.empty()) {
    // apply_alert_config names its keys from "alerts." on.
    if (auto r = alerts::apply_alert_config(config.alerts_json, s.alerts); !r) {
      return r.failure();
    }
  }
  s.api.cors_origins = config.cors_origins;
  if (!config.tokens_file.empty()) {
    auto access = api::load_access(config.tokens_file);
    if (!access) return access.failure().in("tokens_file: ");
    s.api.access = std::move(access).value();
  }
  const auto level = parse_level(config.log_level);
  if (!level)
    return make_error("log_level " + config.log_level + ": debug, info, warning or error");
  s.log_level = *level;
  const auto format = parse_log_format(config.log_format);
  if (!format) return make_error("log_format " + config.log_format + ": text or json");
  s.log_format = *format;
  return s;
}

std::string settings_summary(const Settings& settings) {
  std::size_t rules = 0;
  for (const alerts::Rule& r : settings.alerts.rules) rules += r.enabled ? 1 : 0;
  const std::size_t tokens = settings.api.access.tokens.size();
  return std::to_string(rules) + " alert rule(s) on, " +
         std::to_string(settings.alerts.webhooks.size()) + " webhook(s), " +
         (tokens > 0 ? std::to_string(tokens) + " token(s)" +
                           (settings.api.access.tokens_for_reads ? ", reads need one too" : "")
                     : std::string("read-only API"));
}

std::vector<std::string> restart_only_changes(const ServeConfig& running,
                                              const ServeConfig& loaded) {
  std::vector<std::string> changed;
  auto check = [&changed](bool same, const char* key) {
    if (!same) changed.emplace_back(key);
  };
  check(running.db == loaded.db, "db");
  check(running.read_db == loaded.read_db, "read_db");
  check(running.mission == loaded.mission, "mission");
  check(running.listen == loaded.listen, "listen");
  check(running.tcp_listen == loaded.tcp_listen, "tcp_listen");
  check(running.tcp_connect == loaded.tcp_connect, "tcp_connect");
  check(running.udp_listen == loaded.udp_listen, "udp_listen");
  check(running.drop_dir == loaded.drop_dir, "drop_dir");
  check(running.create_dirs == loaded.create_dirs, "create_dirs");
  check(running.raw_dir == loaded.raw_dir, "raw_dir");
  check(running.settle_s == loaded.settle_s, "settle_s");
  check(running.drop_settle_s == loaded.drop_settle_s, "drop_settle_s");
  check(running.http_threads == loaded.http_threads, "http_threads");
  check(running.workers == loaded.workers, "workers");
  check(running.tls_certificate == loaded.tls_certificate && running.tls_key == loaded.tls_key,
        "tls");
  return changed;
}

}  // namespace staracc::daemon
