// SPDX-License-Identifier: Apache-2.0
// The watchdog's view of the daemon's loops (lib/daemon/include/staracc/daemon/systemd.hpp): a loop
// that stops beating is named, and one that beats again is not.

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "staracc/daemon/systemd.hpp"

namespace staracc::daemon {
namespace {

using namespace std::chrono_literals;

TEST(Heartbeats, ALoopThatStopsBeatingIsNamedAndOneThatBeatsAgainIsNot) {
  Heartbeats beats;
  const std::size_t jobs = beats.add("job worker 0");
  const std::size_t links = beats.add("the links' I/O thread");
  EXPECT_TRUE(beats.stale(1s).empty()) << "a loop's first beat is when it is added";
  std::this_thread::sleep_for(60ms);
  beats.beat(links);
  EXPECT_EQ(beats.stale(30ms), std::vector<std::string>{"job worker 0"});
  beats.beat(jobs);
  EXPECT_TRUE(beats.stale(30ms).empty());
}

TEST(Systemd, OutsideSystemdThereIsNoWatchdogAndNotifyingDoesNothing) {
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
  EXPECT_FALSE(systemd::watchdog_interval());
  systemd::ready("links: none");  // no socket: nothing sent, nothing fails
  systemd::watchdog();
  ::setenv("WATCHDOG_USEC", "3000000", 1);
  const auto interval = systemd::watchdog_interval();
  ::unsetenv("WATCHDOG_USEC");
  ASSERT_TRUE(interval);
  EXPECT_EQ(interval->count(), 3000000);
}

}  // namespace
}  // namespace staracc::daemon
