// SPDX-License-Identifier: Apache-2.0
#pragma once
// The heartbeat of a process's job workers: renews the lease of every job the process
// runs (store::JobQueue::renew_leases), every quarter of the lease, on a store
// connection of its own, until destroyed. While the process lives its jobs stay its
// own, however long one runs; once it dies they are claimed again by another worker
// when their lease runs out.

#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "staracc/core/result.hpp"
#include "staracc/store/store.hpp"

namespace staracc::jobs {

class LeaseKeeper {
 public:
  // Opens its own connection to the store at `location`, for the mission whose jobs
  // the process runs (made if new, as the process's own connections would make it).
  static Result<std::unique_ptr<LeaseKeeper>> start(const std::string& location,
                                                    const std::string& mission, double lease_s);
  LeaseKeeper(const LeaseKeeper&) = delete;
  LeaseKeeper& operator=(const LeaseKeeper&) = delete;
  ~LeaseKeeper();

  double lease_s() const { return lease_s_; }
  // The last renewal's error, if it failed (the keeper goes on trying).
  std::optional<std::string> last_error() const;

 private:
  LeaseKeeper(store::Store store, std::string location, std::string mission, double lease_s);
  void run();

  std::optional<store::Store> store_;  // none after its connection was lost, until reopened
  std::string location_, mission_;
  double lease_s_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::optional<std::string> last_error_;
  std::thread thread_;
};

}  // namespace staracc::jobs
