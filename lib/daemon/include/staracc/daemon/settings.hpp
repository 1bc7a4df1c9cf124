// SPDX-License-Identifier: Apache-2.0
#pragma once
// What a config sets up beyond the store and the links: the alert rules and webhooks
// over the mission's defaults, the API's tokens and CORS origins, and the log's level
// and format. These are what SIGHUP reloads in a running daemon; `staracc serve` and
// `staracc check-config` read them here, so the two cannot disagree about a config.

#include <string>
#include <vector>

#include "staracc/alerts/rules.hpp"
#include "staracc/api/handler.hpp"
#include "staracc/core/result.hpp"
#include "staracc/daemon/config.hpp"
#include "staracc/daemon/log.hpp"
#include "staracc/mission/dictionary.hpp"

namespace staracc::daemon {

struct Settings {
  alerts::AlertConfig alerts;
  api::ApiOptions api;
  Level log_level = Level::kInfo;
  LogFormat log_format = LogFormat::kText;
};

// The settings `config` gives for `mission`; an error names the key, as
// "alerts.rules.nea.limit: must be a number" or "tokens_file: ...".
Result<Settings> settings_of(const ServeConfig& config, const mission::MissionDictionary& mission);

// One line of what the settings set up: "3 alert rule(s) on, 1 webhook(s), 2 token(s)".
std::string settings_summary(const Settings& settings);

// The keys of `loaded` that differ from `running` and take effect only at a restart
// (the store, the mission, the links, the listening address, the threads, TLS).
std::vector<std::string> restart_only_changes(const ServeConfig& running,
                                              const ServeConfig& loaded);

}  // namespace staracc::daemon
