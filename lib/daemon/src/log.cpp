// SPDX-License-Identifier: Apache-2.0
#include "staracc/daemon/log.hpp"

#include <chrono>
#include <cstdio>
#include <mutex>
#include <nlohmann/json.hpp>

#include "staracc/core/text.hpp"
#include "staracc/core/time.hpp"

namespace staracc::daemon {
namespace {

constexpr const char* kNames[] = {"debug", "info", "warning", "error"};

}  // namespace

std::atomic<Level>& log_threshold() {
  static std::atomic<Level> level{Level::kInfo};
  return level;
}

std::atomic<LogFormat>& log_format() {
  static std::atomic<LogFormat> format{LogFormat::kText};
  return format;
}

void log(Level level, const std::string& message) {
  if (level < log_threshold()) return;
  static std::mutex m;
  const double now =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  const char* name = kNames[static_cast<int>(level)];
  std::string line;
  if (log_format() == LogFormat::kJson) {
    // dump() escapes control characters and replaces bytes that are not UTF-8.
    line =
        nlohmann::ordered_json{{"time", format_iso8601(now)}, {"level", name}, {"message", message}}
            .dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
  } else {
    char head[64];
    std::snprintf(head, sizeof head, "%s %-7s ", format_iso8601(now).c_str(), name);
    line = head + escape_control(message);
  }
  const std::lock_guard lock(m);
  std::fprintf(stderr, "%s\n", line.c_str());
  std::fflush(stderr);
}

std::optional<Level> parse_level(std::string_view name) {
  for (int i = 0; i < 4; ++i) {
    if (name == kNames[i]) return static_cast<Level>(i);
  }
  return std::nullopt;
}

std::optional<LogFormat> parse_log_format(std::string_view name) {
  if (name == "text") return LogFormat::kText;
  if (name == "json") return LogFormat::kJson;
  return std::nullopt;
}

}  // namespace staracc::daemon
