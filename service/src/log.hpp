#pragma once
// Log lines on stderr: an ISO 8601 UTC timestamp, a level, the message. One mutex so
// that lines from several threads never interleave. Messages quote what clients and
// stations sent (names, paths, comments), so control characters are escaped: one
// message is always one line, and nobody can forge a line by typing a newline.

#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>

#include "staracc/core/text.hpp"
#include "staracc/core/time.hpp"

namespace staracc::service {

enum class Level { kDebug, kInfo, kWarning, kError };

inline Level& log_threshold() {
  static Level level = Level::kInfo;
  return level;
}

inline void log(Level level, const std::string& message) {
  if (level < log_threshold()) return;
  static std::mutex m;
  static const char* names[] = {"debug", "info", "warning", "error"};
  const double now =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  const std::lock_guard lock(m);
  const std::string line = escape_control(message);
  std::fprintf(stderr, "%s %-7s %s\n", format_iso8601(now).c_str(), names[static_cast<int>(level)],
               line.c_str());
  std::fflush(stderr);
}

}  // namespace staracc::service
