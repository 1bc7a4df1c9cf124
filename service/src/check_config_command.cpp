// SPDX-License-Identifier: Apache-2.0
// staracc check-config: everything `staracc serve` checks of a config before it starts
// (start_checks.hpp), without starting. For ExecStartPre=, ExecReload= (--running) and
// an operator about to restart or reload.

#include <cstdio>
#include <string>

#include "commands.hpp"
#include "options.hpp"
#include "staracc/daemon/config.hpp"
#include "staracc/daemon/settings.hpp"
#include "staracc/daemon/start_checks.hpp"
#include "staracc/mission/dictionary.hpp"

namespace staracc::service {
namespace {

// The checks serve makes at its start, in its order (start_checks.hpp); the first
// failure is the error. What the config sets up, when it is good.
Result<std::string> check(const std::string& path, PortCheck ports) {
  auto config = load_config(path);
  if (!config) return config.failure();
  const ServeConfig& c = config.value();
  auto plan = check_before_start(c, ports);
  if (!plan) return plan.failure().in(path + ": ");
  const std::size_t links = (c.tcp_listen ? 1U : 0U) + (c.udp_listen ? 1U : 0U) +
                            c.tcp_connect.size() + (c.drop_dir.empty() ? 0U : 1U);
  return "mission " + plan.value().mission.mission + ", " + std::to_string(links) + " link(s), " +
         settings_summary(plan.value().settings) + ", API on " + c.listen.host + ":" +
         std::to_string(c.listen.port) + (c.tls_certificate.empty() ? "" : " over TLS") +
         (ports == PortCheck::kRunning ? "; ports not tried (--running)" : "");
}

}  // namespace

int check_config_command(std::span<char* const> args) {
  std::vector<std::string> files;
  bool running = false;
  OptionParser p("staracc check-config [--running] FILE",
                 "Checks a daemon config as 'staracc serve --config FILE' would at its start, "
                 "without\nstarting: the paths, the mission dictionary it names, the alert "
                 "settings, the tokens\nfile, the TLS files and the addresses, each port free "
                 "to listen on. Prints what it\nsets up; exits 0 when good, 2 with the first "
                 "problem, naming the key.");
  p.flag("running",
         "the daemon runs with this config and holds its ports: do not try them (a reload)",
         &running);
  p.positionals("FILE", "the config file (e.g. /etc/staracc/staracc.json)", &files);
  if (const auto done = p.parse_command_line(args, "staracc check-config")) return *done;
  if (files.size() != 1) {
    std::fprintf(stderr, "staracc check-config: give one config file (see --help)\n");
    return kExitUsage;
  }
  const auto r = check(files.front(), running ? PortCheck::kRunning : PortCheck::kBind);
  if (!r) {
    std::fprintf(stderr, "staracc check-config: %s\n", r.error().c_str());
    return kExitUsage;
  }
  std::printf("%s: ok: %s\n", files.front().c_str(), r.value().c_str());
  return kExitOk;
}

}  // namespace staracc::service
