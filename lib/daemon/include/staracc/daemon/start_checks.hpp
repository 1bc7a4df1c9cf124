// SPDX-License-Identifier: Apache-2.0
#pragma once
// What `staracc serve` checks of its config before it creates or opens anything, and
// what `staracc check-config` checks: one list for both, so that a config that passes
// check-config is one serve starts with, and a config serve would refuse is refused
// by check-config with the same words (issue 35). Each failure is a bad config: exit 2.

#include <string>

#include "staracc/core/result.hpp"
#include "staracc/daemon/config.hpp"
#include "staracc/daemon/settings.hpp"
#include "staracc/mission/dictionary.hpp"

namespace staracc::daemon {

// Whether the ports are tried: a daemon already running with the config holds them
// (a reload's check), so binding them would only say they are taken.
enum class PortCheck { kBind, kRunning };

struct StartPlan {
  mission::MissionDictionary mission;
  Settings settings;
};

// In serve's order, the first failure the error: the paths (check_paths), the mission
// dictionary, the alert, token and log settings, the TLS files, then the addresses:
// each a numeric IP (no name to resolve), no two listeners on one TCP or one UDP port
// of one address, and (PortCheck::kBind) each listening address free to bind now.
Result<StartPlan> check_before_start(const ServeConfig& config, PortCheck ports);

// The addresses alone (the last step above).
Result<void> check_addresses(const ServeConfig& config, PortCheck ports);

}  // namespace staracc::daemon
