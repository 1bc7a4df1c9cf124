// SPDX-License-Identifier: Apache-2.0
#include "staracc/jobs/worker_pool.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <mutex>
#include <thread>

#include "staracc/core/time.hpp"
#include "staracc/link/decoder.hpp"
#include "staracc/sim/archive.hpp"
#include "staracc/sim/scenario.hpp"
#include "test_store.hpp"

namespace staracc::jobs {
namespace {

class WorkerPoolTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("staracc-pool-" + std::to_string(getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    mission_ = mission::default_mission().value();
    db_ = testing::store_location(dir_, "t.db");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // Stores `orbits` of simulated PuJiang-1 downlink in the store at db_.
  void ingest(double orbits) {
    auto s = store::Store::open(db_, mission_);
    ASSERT_TRUE(s.ok()) << s.error();
    const sim::SimulatedData d = sim::simulate(sim::pujiang1_scenario(orbits, 1));
    auto w = s.value().samples().begin_ingest(mission_, "a.cadu", "file", std::nullopt);
    ASSERT_TRUE(w.ok()) << w.error();
    link::Decoder dec(mission_, *w.value());
    sim::write_archive(d, mission_, {false, 1},
                       [&](std::span<const std::uint8_t> b) { dec.push(b); });
    dec.finish();
    ASSERT_TRUE(w.value()->finish(dec.counters()).ok());
  }

  std::int64_t jobs_in(store::JobState state) {
    auto s = store::Store::open(db_, mission_.mission, store::MissionUse::kExisting);
    EXPECT_TRUE(s.ok()) << s.error();
    if (!s) return -1;
    const auto counts = s.value().jobs().counts();
    EXPECT_TRUE(counts.ok());
    const auto it = counts.value().find(state);
    return it == counts.value().end() ? 0 : it->second;
  }

  // Two threads that end when drained, on a store that is not there.
  PoolOptions drained_on_absent_store() const {
    PoolOptions options;
    options.db = testing::absent_store_location(dir_, "absent.db");
    options.job = {0, 5};
    options.threads = 2;
    options.until_drained = true;
    return options;
  }

  // The pool's log lines, kept.
  PoolHooks kept_log() {
    PoolHooks hooks;
    hooks.log = [this](bool error, const std::string& line) {
      const std::lock_guard lock(mutex_);
      log_ += (error ? "error: " : "info: ") + line + "\n";
    };
    return hooks;
  }
  std::string log() {
    const std::lock_guard lock(mutex_);
    return log_;
  }

  std::filesystem::path dir_;
  std::string db_;
  mission::MissionDictionary mission_;
  std::mutex mutex_;
  std::string log_;
};

// process: the queued jobs on two threads, each its own connection, until none is left.
TEST_F(WorkerPoolTest, ABatchRunsEveryQueuedJobOnItsThreadsAndEndsWhenDrained) {
  ingest(3.2);
  {
    auto s = store::Store::open(db_, mission_);
    ASSERT_TRUE(s.ok());
    OrbitJobs jobs(s.value(), mission_, {0, 5});
    ASSERT_EQ(jobs.schedule(unix_now()).value(), 4u);  // the last closed by the clock
  }
  PoolOptions options;
  options.db = db_;
  options.job = {0, 5};
  options.threads = 2;
  options.until_drained = true;
  options.stop_on_store_error = true;
  PoolHooks hooks = kept_log();
  std::atomic<std::size_t> outcomes{0};
  hooks.outcome = [&outcomes](const JobOutcome& o) {
    EXPECT_TRUE(o.result.ok()) << o.result.error();
    ++outcomes;
  };
  const std::atomic<bool> never{false};
  WorkerPool pool(options, mission_, hooks, never);
  pool.start();
  const Result<void> done = pool.join();
  ASSERT_TRUE(done.ok()) << done.error();
  EXPECT_TRUE(pool.finished());
  EXPECT_EQ(pool.ran(), 4u);
  EXPECT_EQ(pool.failed(), 0u);
  EXPECT_EQ(outcomes, 4u);
  EXPECT_EQ(jobs_in(store::JobState::kDone), 4);
  EXPECT_EQ(log(), "");
}

// A batch on a store that is not there ends at once with the store's error.
TEST_F(WorkerPoolTest, ABatchEndsOnTheFirstStoreErrorAndReturnsIt) {
  PoolOptions options = drained_on_absent_store();
  options.stop_on_store_error = true;
  const std::atomic<bool> never{false};
  WorkerPool pool(options, mission_, kept_log(), never);
  pool.start();
  const Result<void> done = pool.join();
  ASSERT_FALSE(done.ok());
  EXPECT_FALSE(done.error().empty());
  EXPECT_EQ(pool.ran(), 0u);
}

// staracc worker --once: a pool that ends when drained, not a batch, cannot drain a
// store it cannot open; join() says so (the worker then exits 1), and the error is logged.
TEST_F(WorkerPoolTest, APoolThatEndsWhenDrainedFailsOnAStoreItCannotOpen) {
  const PoolOptions options = drained_on_absent_store();
  const std::atomic<bool> never{false};
  WorkerPool pool(options, mission_, kept_log(), never);
  pool.start();
  const Result<void> done = pool.join();
  ASSERT_FALSE(done.ok());
  EXPECT_EQ(pool.ran(), 0u);
  EXPECT_FALSE(log().empty());
}

// serve: a store not there yet is waited for; once it is, thread 0 finds the orbits
// and queues their jobs, the threads run them, and the stop flag ends them.
TEST_F(WorkerPoolTest, AServingPoolWaitsForItsStoreSchedulesRunsAndStopsOnTheFlag) {
  PoolOptions options;
  options.db = testing::absent_store_location(dir_, "later.db");
  options.job = {0, 5};
  options.threads = 2;
  options.schedule = true;
  options.rest_s = 0.1;
  PoolHooks hooks = kept_log();
  std::atomic<std::size_t> queued{0};
  std::atomic<std::size_t> beats{0};
  hooks.queued = [&queued](std::size_t n) { queued += n; };
  hooks.beat = [&beats](std::size_t) { ++beats; };
  std::atomic<bool> stop{false};
  WorkerPool pool(options, mission_, hooks, stop);
  pool.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_NE(log().find("; trying again"), std::string::npos) << log();
  // The store appears whole: a copy of one filled elsewhere (a file renamed into place,
  // or a database made from it as a template).
  ingest(2.2);
  if (testing::testing_postgres()) {
    ASSERT_EQ(testing::copy_store(db_, dir_, "later.db"), options.db);
  } else {
    std::filesystem::copy_file(db_, dir_ / "later.part");
    std::filesystem::rename(dir_ / "later.part", options.db);
  }
  db_ = options.db;
  // Settled once every job is done and none queued, twice in a row, rounds apart.
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  int settled = 0;
  while (settled < 2 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    const bool all_done =
        jobs_in(store::JobState::kDone) == 3 && jobs_in(store::JobState::kQueued) == 0;
    settled = all_done ? settled + 1 : 0;
  }
  stop = true;
  ASSERT_TRUE(pool.join().ok());
  EXPECT_GE(pool.ran(), 3u);
  EXPECT_GE(queued, 3u);
  EXPECT_GT(beats, 0u);
  EXPECT_NE(log().find("connected to the store again"), std::string::npos) << log();
  EXPECT_EQ(jobs_in(store::JobState::kDone), 3);
}

}  // namespace
}  // namespace staracc::jobs
