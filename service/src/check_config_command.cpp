// staracc check-config: everything `staracc serve` checks of a config before it starts,
// without starting: the file, the mission dictionary it names, the alert settings over
// that mission's defaults, the tokens file and the TLS files. For ExecStartPre= and for
// an operator about to reload.

#include <cstdio>
#include <fstream>
#include <string>

#include "commands.hpp"
#include "config.hpp"
#include "options.hpp"
#include "staracc/alerts/rules.hpp"
#include "staracc/api/auth.hpp"
#include "staracc/mission/dictionary.hpp"

namespace staracc::service {
namespace {

// The checks, in the order serve makes them; the first failure is the error. What the
// config sets up, when it is good.
Result<std::string> check(const std::string& path) {
  auto config = load_config(path);
  if (!config) return Error{config.error()};
  const ServeConfig& c = config.value();
  auto mission = mission::load_mission_or_default(c.mission);
  if (!mission) return make_error(path + ": mission: " + mission.error());
  alerts::AlertConfig alerts = alerts::default_alert_config(mission.value());
  if (!c.alerts_json.empty()) {
    if (auto r = alerts::apply_alert_config(c.alerts_json, alerts); !r)
      return make_error(path + ": alerts: " + r.error());
  }
  std::size_t tokens = 0;
  if (!c.tokens_file.empty()) {
    auto access = api::load_access(c.tokens_file);
    if (!access) return make_error(path + ": tokens_file: " + access.error());
    tokens = access.value().tokens.size();
  }
  for (const std::string* file : {&c.tls_certificate, &c.tls_key}) {
    if (!file->empty() && !std::ifstream(*file)) {
      return make_error(path + ": tls: cannot read " + *file);
    }
  }
  std::size_t rules = 0;
  for (const alerts::Rule& r : alerts.rules) rules += r.enabled ? 1 : 0;
  const std::size_t links = (c.tcp_listen ? 1U : 0U) + (c.udp_listen ? 1U : 0U) +
                            c.tcp_connect.size() + (c.drop_dir.empty() ? 0U : 1U);
  return "mission " + mission.value().mission + ", " + std::to_string(links) + " link(s), " +
         std::to_string(rules) + " alert rule(s) on, " + std::to_string(alerts.webhooks.size()) +
         " webhook(s), " + (tokens > 0 ? std::to_string(tokens) + " token(s)" : "read-only API") +
         ", API on " + c.listen.host + ":" + std::to_string(c.listen.port) +
         (c.tls_certificate.empty() ? "" : " over TLS");
}

}  // namespace

int check_config_command(std::span<char* const> args) {
  std::vector<std::string> files;
  OptionParser p("staracc check-config FILE",
                 "Checks a daemon config as 'staracc serve --config FILE' would at its start, "
                 "without\nstarting: the file, the mission dictionary it names, the alert "
                 "settings, the tokens\nfile and the TLS files. Prints what it sets up; exits 0 "
                 "when good, 2 with the\nfirst problem, naming the key.");
  p.positionals("FILE", "the config file (e.g. /etc/staracc/staracc.json)", &files);
  if (const auto done = p.parse_command_line(args, "staracc check-config")) return *done;
  if (files.size() != 1) {
    std::fprintf(stderr, "staracc check-config: give one config file (see --help)\n");
    return kExitUsage;
  }
  const auto r = check(files.front());
  if (!r) {
    std::fprintf(stderr, "staracc check-config: %s\n", r.error().c_str());
    return kExitUsage;
  }
  std::printf("%s: ok: %s\n", files.front().c_str(), r.value().c_str());
  return kExitOk;
}

}  // namespace staracc::service
