// SPDX-License-Identifier: Apache-2.0
#pragma once
// The daemon's side of systemd's service protocol (sd_notify(3), libsystemd): READY
// once it serves, STATUS lines, STOPPING, and the watchdog. Outside systemd (no
// $NOTIFY_SOCKET) every call does nothing, so `staracc serve` behaves the same by hand.
//
// The watchdog proves more than that the process exists: `Heartbeats` holds a beat
// per loop that must keep turning (the job workers, the links' I/O thread), and the
// main thread pings systemd only while every one of them has beaten recently. A loop
// that hangs stops the pings, and systemd restarts the daemon (WatchdogSec= in the
// unit), which then recovers what it had received from its raw archives.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

namespace staracc::daemon {

class Heartbeats {
 public:
  // A loop to watch; call before the threads start. Its first beat is now.
  std::size_t add(std::string name);
  void beat(std::size_t id);
  // The loops whose last beat is older than `within`.
  std::vector<std::string> stale(std::chrono::steady_clock::duration within) const;

 private:
  static std::int64_t now_ns();
  std::vector<std::string> names_;
  std::deque<std::atomic<std::int64_t>> last_ns_;  // a deque: atomics never move
};

namespace systemd {

// The watchdog interval systemd asks for (WatchdogSec=), if any.
std::optional<std::chrono::microseconds> watchdog_interval();
void ready(const std::string& status);
void status(const std::string& status);
// A reload begins; ready() again ends it.
void reloading();
void stopping();
void watchdog();

}  // namespace systemd

}  // namespace staracc::daemon
