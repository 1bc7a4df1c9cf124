// SPDX-License-Identifier: Apache-2.0
#pragma once
// Log lines on stderr, one per message, from any thread without interleaving: as text,
// an ISO 8601 UTC timestamp, a level and the message, or with --log-format json one
// JSON object per line ({"time", "level", "message"}) for journald or Loki. Messages
// quote what clients and stations sent (names, paths, comments), so control characters
// are escaped in text and JSON alike: one message is always one line, and nobody can
// forge a line by typing a newline.

#include <atomic>
#include <optional>
#include <string>
#include <string_view>

namespace staracc::daemon {

enum class Level { kDebug, kInfo, kWarning, kError };
enum class LogFormat { kText, kJson };

// Read by every thread, set at start and by a reload (SIGHUP).
std::atomic<Level>& log_threshold();
std::atomic<LogFormat>& log_format();
void log(Level level, const std::string& message);

// "debug", "info", "warning", "error"; and "text", "json".
std::optional<Level> parse_level(std::string_view name);
std::optional<LogFormat> parse_log_format(std::string_view name);

}  // namespace staracc::daemon
