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
#include "settings.hpp"
#include "staracc/mission/dictionary.hpp"

namespace staracc::service {
namespace {

// The checks serve makes at its start, in its order; the first failure is the error.
// What the config sets up, when it is good.
Result<std::string> check(const std::string& path) {
  auto config = load_config(path);
  if (!config) return config.failure();
  const ServeConfig& c = config.value();
  if (auto r = check_paths(c); !r) return r.failure().in(path + ": ");
  auto mission = mission::load_mission_or_default(c.mission);
  if (!mission) return mission.failure().in(path + ": mission: ");
  auto settings = settings_of(c, mission.value());
  if (!settings) return settings.failure().in(path + ": ");
  for (const std::string* file : {&c.tls_certificate, &c.tls_key}) {
    if (!file->empty() && !std::ifstream(*file)) {
      return make_error(path + ": tls: cannot read " + *file);
    }
  }
  const std::size_t links = (c.tcp_listen ? 1U : 0U) + (c.udp_listen ? 1U : 0U) +
                            c.tcp_connect.size() + (c.drop_dir.empty() ? 0U : 1U);
  return "mission " + mission.value().mission + ", " + std::to_string(links) + " link(s), " +
         settings_summary(settings.value()) + ", API on " + c.listen.host + ":" +
         std::to_string(c.listen.port) + (c.tls_certificate.empty() ? "" : " over TLS");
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
