// SPDX-License-Identifier: Apache-2.0
#include "staracc/daemon/systemd.hpp"

#include <systemd/sd-daemon.h>

namespace staracc::daemon {

std::size_t Heartbeats::add(std::string name) {
  names_.push_back(std::move(name));
  last_ns_.emplace_back(now_ns());
  return names_.size() - 1;
}

void Heartbeats::beat(std::size_t id) { last_ns_[id].store(now_ns(), std::memory_order_relaxed); }

std::vector<std::string> Heartbeats::stale(std::chrono::steady_clock::duration within) const {
  const std::int64_t limit =
      now_ns() - std::chrono::duration_cast<std::chrono::nanoseconds>(within).count();
  std::vector<std::string> out;
  for (std::size_t i = 0; i < names_.size(); ++i) {
    if (last_ns_[i].load(std::memory_order_relaxed) < limit) out.push_back(names_[i]);
  }
  return out;
}

std::int64_t Heartbeats::now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

namespace systemd {
namespace {

// Status text goes into a NAME=VALUE line: a newline would start another assignment.
std::string one_line(std::string s) {
  for (char& c : s) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return s;
}

}  // namespace

std::optional<std::chrono::microseconds> watchdog_interval() {
  std::uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) <= 0 || usec == 0) return std::nullopt;
  return std::chrono::microseconds(usec);
}

void ready(const std::string& status) {
  sd_notify(0, ("READY=1\nSTATUS=" + one_line(status)).c_str());
}

void status(const std::string& status) { sd_notify(0, ("STATUS=" + one_line(status)).c_str()); }

void reloading() {
  // systemd 253's Type=notify-reload wants the time of the reload beside it (sd_notify(3)).
  const auto usec = std::chrono::duration_cast<std::chrono::microseconds>(
                        std::chrono::steady_clock::now().time_since_epoch())
                        .count();
  sd_notify(
      0,
      ("RELOADING=1\nSTATUS=reloading the config\nMONOTONIC_USEC=" + std::to_string(usec)).c_str());
}

void stopping() { sd_notify(0, "STOPPING=1\nSTATUS=stopping: committing open data"); }

void watchdog() { sd_notify(0, "WATCHDOG=1"); }

}  // namespace systemd
}  // namespace staracc::daemon
