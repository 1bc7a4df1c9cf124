// SPDX-License-Identifier: Apache-2.0
#include "staracc/jobs/worker_pool.hpp"

#include <algorithm>
#include <chrono>

#include "staracc/core/time.hpp"

namespace staracc::jobs {

WorkerPool::WorkerPool(PoolOptions options, const mission::MissionDictionary& mission,
                       PoolHooks hooks, const std::atomic<bool>& stop)
    : options_(std::move(options)), mission_(mission), hooks_(std::move(hooks)), stop_(stop) {}

WorkerPool::~WorkerPool() {
  for (std::thread& t : threads_) {
    if (t.joinable()) t.join();
  }
}

void WorkerPool::start() {
  const std::size_t n = options_.run ? std::max<std::size_t>(options_.threads, 1) : 1;
  threads_.reserve(n);
  for (std::size_t i = 0; i < n; ++i) threads_.emplace_back([this, i] { work(i); });
}

Result<void> WorkerPool::join() {
  for (std::thread& t : threads_) {
    if (t.joinable()) t.join();
  }
  const std::lock_guard lock(error_mutex_);
  if (batch_error_) return *batch_error_;
  return {};
}

void WorkerPool::log(bool error, const std::string& line) const {
  if (hooks_.log) hooks_.log(error, line);
}

void WorkerPool::fail_batch(const Error& e) {
  const std::lock_guard lock(error_mutex_);
  if (!batch_error_) batch_error_ = e;
  batch_failed_ = true;
}

// Rests in steps of 0.1 s, beating, so that a stop or the watchdog never waits on it.
void WorkerPool::rest(std::size_t thread, double seconds) const {
  for (double waited = 0; waited < seconds && !stopping(); waited += 0.1) {
    if (hooks_.beat) hooks_.beat(thread);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

// A connection, waited for with backoff (0.2 s doubling to 5 s) where the store is
// down, the first failure and the reconnection logged. A batch fails instead, and a
// pool that ends when drained ends here too: there is nothing it can run.
std::optional<store::Store> WorkerPool::connect(std::size_t thread) {
  double backoff_s = 0;
  while (!stopping()) {
    // By the mission's name: opening writes nothing (a full disk lets it open, and the
    // rounds say what fails); the process that filled the store recorded its dictionary.
    auto s = store::Store::open(options_.db, mission_.mission, store::MissionUse::kExisting);
    if (s) {
      if (backoff_s > 0) log(false, "connected to the store again");
      return std::move(s).value();
    }
    if (options_.stop_on_store_error) {
      fail_batch(s.failure());
      return std::nullopt;
    }
    // A pool that ends when drained cannot drain a store it cannot open: that is
    // its failure, which join() returns (`staracc worker --once` exits 1).
    if (options_.until_drained) {
      log(true, s.error());
      fail_batch(s.failure());
      return std::nullopt;
    }
    if (backoff_s == 0) log(true, s.error() + "; trying again");
    backoff_s = std::clamp(backoff_s * 2, 0.2, 5.0);
    rest(thread, backoff_s);
  }
  return std::nullopt;
}

void WorkerPool::work(std::size_t thread) {
  double backoff_s = 0;  // after a connection whose rounds failed at once
  bool log_errors = true;
  while (!stopping()) {
    std::optional<store::Store> s = connect(thread);
    if (!s) break;
    bool went_well = false;  // a round on this connection
    if (rounds(thread, *s, log_errors, went_well)) break;
    // The store failed in a way a new connection may mend (then a new one is opened),
    // no faster than a store that opens but fails at once (a full disk) allows.
    backoff_s = went_well ? 0.2 : std::clamp(backoff_s * 2, 0.2, 5.0);
    rest(thread, backoff_s);
  }
  ++finished_;
}

bool WorkerPool::rounds(std::size_t thread, store::Store& s, bool& log_errors, bool& went_well) {
  OrbitJobs jobs(s, mission_, options_.job);
  jobs.analyse_units_on(unit_threads_per_worker(options_.threads));
  if (options_.lease_s) jobs.lease_for(*options_.lease_s);
  const bool schedules = options_.schedule && thread == 0;
  const bool runs = options_.run;
  // A failure: a batch ends with it; the first of a failing streak is logged; one that
  // a new connection may mend (a lost connection, an unwritable store) ends the rounds.
  const auto failed = [&](const Error& e) {
    if (options_.stop_on_store_error) {
      fail_batch(e);
      return true;
    }
    if (log_errors) log(true, e.message);
    log_errors = false;
    return e.kind == ErrorKind::kUnavailable || s.connection_lost();
  };
  while (!stopping()) {
    if (hooks_.beat) hooks_.beat(thread);
    const std::shared_ptr<const alerts::AlertEngine> rules =
        hooks_.rules ? hooks_.rules() : nullptr;
    jobs.use_alerts(rules.get());
    bool round_failed = false;
    if (schedules) {
      if (auto q = jobs.schedule(unix_now()); !q) {
        round_failed = true;
        if (failed(q.failure())) return options_.stop_on_store_error;
      } else if (q.value() > 0 && hooks_.queued) {
        hooks_.queued(q.value());
      }
    }
    bool drained = !runs;
    while (runs && !stopping()) {
      const auto next = jobs.run_next();
      if (!next) {
        round_failed = true;
        if (failed(next.failure())) return options_.stop_on_store_error;
        break;
      }
      if (!next.value()) {
        drained = true;
        break;
      }
      ++ran_;
      if (!next.value()->result) ++failed_;
      if (hooks_.outcome) hooks_.outcome(*next.value());
      if (hooks_.beat) hooks_.beat(thread);
    }
    if (!round_failed) {
      went_well = true;
      log_errors = true;  // a round that went well ends a failing streak
    }
    if (options_.until_drained && drained) return true;
    rest(thread, options_.rest_s);
  }
  return true;
}

}  // namespace staracc::jobs
