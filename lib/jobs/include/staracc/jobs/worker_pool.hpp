// SPDX-License-Identifier: Apache-2.0
#pragma once
// The job threads of a process: `staracc serve`'s workers, `staracc worker`'s and
// `staracc process`'s, one loop for all three. Each thread has its own store
// connection (claiming a job is one atomic UPDATE, so no two threads take the same
// one) and runs rounds until stopped: thread 0 may first find the orbits and queue
// the due jobs, then every thread runs queued jobs until none is left for it, and
// rests. A store that cannot be reached is waited for, with backoff, and a connection
// that is lost (a restarted PostgreSQL, a full disk) is opened again; a batch instead
// ends on the first store error and returns it.

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "staracc/alerts/engine.hpp"
#include "staracc/core/result.hpp"
#include "staracc/jobs/orbit_jobs.hpp"
#include "staracc/mission/dictionary.hpp"

namespace staracc::jobs {

struct PoolOptions {
  std::string db;  // the store: an SQLite file or a postgresql:// URI
  JobOptions job;
  std::size_t threads = 1;
  bool schedule = false;  // thread 0 finds the orbits and queues the due jobs each round
  bool run = true;        // false: thread 0 only schedules (serve --workers 0)
  // A thread ends once no job is left for it; a store it cannot open ends it too, and
  // join() returns that error.
  bool until_drained = false;
  // A batch (`staracc process`): the first store error ends every thread, and join()
  // returns it. Otherwise errors are logged and the store is tried again.
  bool stop_on_store_error = false;
  std::optional<double> lease_s;  // a claimed job's lease, if not the store's default
  double rest_s = 1.0;            // between rounds
};

// What the pool tells its process: a log line (`error` or information), each job's
// outcome, the jobs a round queued, and a heartbeat of thread `i` (its loop is alive).
struct PoolHooks {
  std::function<void(bool error, const std::string& line)> log;
  std::function<void(const JobOutcome&)> outcome;
  std::function<void(std::size_t queued)> queued;
  std::function<void(std::size_t thread)> beat;
  // The alert rules of a round, kept to the round's end whatever a reload does; null:
  // the jobs are not evaluated.
  std::function<std::shared_ptr<const alerts::AlertEngine>()> rules;
};

class WorkerPool {
 public:
  // `stop` ends the threads (each after the job in hand); it may be a signal's flag.
  WorkerPool(PoolOptions options, const mission::MissionDictionary& mission, PoolHooks hooks,
             const std::atomic<bool>& stop);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Starts the threads: options.threads of them, or one that only schedules.
  void start();
  // Waits for every thread; a batch's store error, or a drained pool's store that
  // could not be opened, else success.
  Result<void> join();

  std::size_t ran() const { return ran_; }
  std::size_t failed() const { return failed_; }
  // Every thread has ended (a batch's progress line waits for this).
  bool finished() const { return finished_ == threads_.size(); }

 private:
  void work(std::size_t thread);
  // The rounds on one connection, until stopped, drained or a store error that a new
  // connection may mend; whether the thread is done. `log_errors`: the next error is
  // the first of a failing streak; `went_well`: a round on this connection did.
  bool rounds(std::size_t thread, store::Store& store, bool& log_errors, bool& went_well);
  std::optional<store::Store> connect(std::size_t thread);
  bool stopping() const { return stop_ || batch_failed_; }
  void fail_batch(const Error& e);
  void log(bool error, const std::string& line) const;
  void rest(std::size_t thread, double seconds) const;

  PoolOptions options_;
  const mission::MissionDictionary& mission_;
  PoolHooks hooks_;
  const std::atomic<bool>& stop_;
  std::atomic<bool> batch_failed_{false};
  std::atomic<std::size_t> ran_{0}, failed_{0}, finished_{0};
  std::mutex error_mutex_;
  std::optional<Error> batch_error_;
  std::vector<std::thread> threads_;
};

}  // namespace staracc::jobs
