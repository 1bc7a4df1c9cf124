// SPDX-License-Identifier: Apache-2.0
// staracc worker: a process that only runs orbit jobs, on any host that reaches the
// store. Any number of them share one queue: a claim leases its job to the process,
// a LeaseKeeper renews the leases while it lives, and the job of a worker that died
// is claimed again by another once its lease runs out (store/jobs.hpp).

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "options.hpp"
#include "staracc/core/time.hpp"
#include "staracc/daemon/alert_threads.hpp"
#include "staracc/daemon/config.hpp"
#include "staracc/daemon/log.hpp"
#include "staracc/daemon/settings.hpp"
#include "staracc/jobs/lease_keeper.hpp"
#include "staracc/jobs/orbit_jobs.hpp"
#include "staracc/jobs/worker_pool.hpp"
#include "staracc/mission/dictionary.hpp"

namespace staracc::service {
namespace {

std::atomic<bool> g_worker_stop{false};
void on_worker_signal(int) { g_worker_stop = true; }

struct WorkerFlags {
  std::string config_path, db, mission_path, threads = "1", lease = "30", poll = "1";
  bool schedule = false, once = false;
};

std::optional<int> parse_worker_flags(std::span<char* const> args, WorkerFlags& f) {
  OptionParser p(
      "staracc worker --db PATH|URI [--config FILE] [--mission FILE|NAME] [--threads N] "
      "[--lease SECONDS] [--poll SECONDS] [--schedule] [--once]",
      "Runs the store's queued orbit jobs, and nothing else, until SIGTERM or SIGINT:\n"
      "any number of workers on any hosts share one store (a postgresql:// URI, or an\n"
      "SQLite file on this host). Each job claimed is leased to this process for\n"
      "--lease seconds and renewed every quarter of it while the process lives; the job\n"
      "of a worker that dies is claimed again by another once its lease runs out. Jobs\n"
      "are evaluated against the alert rules of --config (as staracc serve's), or the\n"
      "mission's defaults. With --schedule it also finds the orbits and queues their\n"
      "jobs (else staracc serve or process does); with --once it stops when the queue\n"
      "is empty. A worker runs its mission's jobs only (the config's or --mission's): a\n"
      "store of several satellites has workers for each.");
  p.value("config", "FILE", "the daemon's JSON config: its db, mission and alert rules",
          &f.config_path);
  p.value("db", "PATH|URI", "the store (overrides the config's)", &f.db);
  p.mission(&f.mission_path);
  p.value("threads", "N", "job threads (default 1)", &f.threads);
  p.value("lease", "SECONDS", "how long a job stays this worker's without a renewal (default 30)",
          &f.lease);
  p.value("poll", "SECONDS", "how long to wait when the queue is empty (default 1)", &f.poll);
  p.flag("schedule", "also find the orbits and queue the jobs that are due", &f.schedule);
  p.flag("once", "stop when no job is queued", &f.once);
  if (const auto done = p.parse_command_line(args, "staracc worker")) return done;
  if (f.db.empty() && f.config_path.empty()) {
    std::fprintf(stderr, "staracc worker: give --db PATH|URI or --config FILE (see --help)\n");
    return kExitUsage;
  }
  return std::nullopt;
}

}  // namespace

int worker_command(std::span<char* const> args) {
  WorkerFlags f;
  if (const auto done = parse_worker_flags(args, f)) return *done;
  ServeConfig config;
  if (!f.config_path.empty()) {
    auto loaded = load_config(f.config_path);
    if (!loaded) {
      std::fprintf(stderr, "staracc worker: %s\n", loaded.error().c_str());
      return kExitUsage;
    }
    config = std::move(loaded).value();
  }
  if (!f.db.empty()) config.db = f.db;
  if (!f.mission_path.empty()) config.mission = f.mission_path;
  const auto threads = parse_count(f.threads, "--threads", 1, 64);
  const auto lease = parse_seconds(f.lease, "--lease");
  const auto poll = parse_seconds(f.poll, "--poll");
  const std::string usage = !threads ? threads.error()
                            : !lease ? lease.error()
                            : !poll  ? poll.error()
                                     : "";
  if (!usage.empty()) {
    std::fprintf(stderr, "staracc worker: %s\n", usage.c_str());
    return kExitUsage;
  }
  if (lease.value() < 1) {
    std::fprintf(stderr, "staracc worker: --lease must be 1 s or more\n");
    return kExitUsage;
  }
  log_threshold() = parse_level(config.log_level).value_or(Level::kInfo);
  log_format() = parse_log_format(config.log_format).value_or(LogFormat::kText);
  auto mission = mission::load_mission_or_default(config.mission);
  if (!mission) {
    std::fprintf(stderr, "staracc worker: %s\n", mission.error().c_str());
    return kExitFailure;
  }
  auto settings = settings_of(config, mission.value());
  if (!settings) {
    std::fprintf(stderr, "staracc worker: %s\n", settings.error().c_str());
    return kExitUsage;
  }
  const std::shared_ptr<const alerts::AlertEngine> rules =
      std::make_shared<const alerts::AlertEngine>(settings.value().alerts, mission.value());
  auto keeper = jobs::LeaseKeeper::start(config.db, mission.value().mission, lease.value());
  if (!keeper) {
    std::fprintf(stderr, "staracc worker: %s\n", keeper.error().c_str());
    return kExitFailure;
  }
  struct sigaction sa {};
  sa.sa_handler = on_worker_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  log(Level::kInfo, "worker " + store::this_worker() + ": " + std::to_string(threads.value()) +
                        " thread(s) on " + store::redacted_location(config.db) + ", lease " +
                        std::to_string(static_cast<int>(lease.value())) + " s");
  jobs::PoolOptions options;
  options.db = config.db;
  options.job = {config.settle_s, 5.0};
  options.threads = threads.value();
  options.schedule = f.schedule;
  options.until_drained = f.once;
  options.lease_s = lease.value();
  options.rest_s = poll.value();
  jobs::PoolHooks hooks;
  hooks.log = [](bool error, const std::string& line) {
    log(error ? Level::kError : Level::kInfo, "worker: " + line);
  };
  hooks.outcome = log_job_outcome;
  hooks.queued = [](std::size_t n) {
    log(Level::kInfo, "worker: " + std::to_string(n) + " orbit job(s) queued");
  };
  // One set of rules for the worker's life: each round gets its own reference to it.
  hooks.rules = [&rules] { return std::shared_ptr<const alerts::AlertEngine>(rules); };
  jobs::WorkerPool pool(options, mission.value(), hooks, g_worker_stop);
  pool.start();
  // Its errors were logged as they came; the one join() gives is a --once worker's
  // store that could not be opened: nothing was drained, which is a failure.
  const Result<void> joined = pool.join();
  log(Level::kInfo, "worker stopped: " + std::to_string(pool.ran()) + " job(s) run");
  return joined ? kExitOk : kExitFailure;
}

}  // namespace staracc::service
