// SPDX-License-Identifier: Apache-2.0
#include "staracc/jobs/lease_keeper.hpp"

#include <chrono>

namespace staracc::jobs {

Result<std::unique_ptr<LeaseKeeper>> LeaseKeeper::start(const std::string& location,
                                                        const std::string& mission,
                                                        double lease_s) {
  auto s = store::Store::open(location, mission);
  if (!s) return s.failure();
  return std::unique_ptr<LeaseKeeper>(
      new LeaseKeeper(std::move(s).value(), location, mission, lease_s));
}

LeaseKeeper::LeaseKeeper(store::Store store, std::string location, std::string mission,
                         double lease_s)
    : store_(std::move(store)),
      location_(std::move(location)),
      mission_(std::move(mission)),
      lease_s_(lease_s),
      thread_([this] { run(); }) {}

LeaseKeeper::~LeaseKeeper() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

std::optional<std::string> LeaseKeeper::last_error() const {
  std::lock_guard lock(mutex_);
  return last_error_;
}

void LeaseKeeper::run() {
  // A quarter of the lease: three renewals may fail (a busy store, a restarted
  // primary) before another worker may take a job.
  const auto period = std::chrono::duration<double>(lease_s_ / 4);
  std::unique_lock lock(mutex_);
  while (!wake_.wait_for(lock, period, [this] { return stop_; })) {
    lock.unlock();
    if (!store_) {
      // The last connection was lost (a PostgreSQL restart): a new one, or the error.
      auto s = store::Store::open(location_, mission_, store::MissionUse::kExisting);
      if (!s) {
        lock.lock();
        last_error_ = s.error();
        continue;
      }
      store_.emplace(std::move(s).value());
    }
    auto renewed = store_->jobs().renew_leases(lease_s_);
    if (!renewed && store_->connection_lost()) store_.reset();
    lock.lock();
    last_error_ = renewed ? std::nullopt : std::optional<std::string>(renewed.error());
  }
}

}  // namespace staracc::jobs
