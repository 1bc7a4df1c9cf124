// SPDX-License-Identifier: Apache-2.0
// staracc process: find the orbits in a store and run the accuracy job of each.

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "options.hpp"
#include "staracc/core/time.hpp"
#include "staracc/jobs/lease_keeper.hpp"
#include "staracc/jobs/orbit_jobs.hpp"
#include "staracc/jobs/worker_pool.hpp"
#include "staracc/report/json.hpp"

namespace staracc::service {
namespace {

// A figure of the catalogue from a stored result, or "-" where it is null.
std::string figure(const nlohmann::json& j, std::string_view name, const std::string& unit = "",
                   const std::string& axis = "") {
  const auto v = report::figure_at(j, *analysis::find_figure(name), unit, axis);
  if (!v) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", *v);
  return b;
}

std::string pad_left(const std::string& s, std::size_t width) {
  return s.size() >= width ? s : std::string(width - s.size(), ' ') + s;
}

struct ProcessFlags {
  std::string db_path, mission_path, settle_text = "0", workers_text = "1";
  bool json_out = false, reprocess = false;
};

// The flags; an exit code when the command is done (--help, a usage error).
std::optional<int> parse_process_flags(std::span<char* const> args, ProcessFlags& f) {
  OptionParser p(
      "staracc process --db PATH [--mission FILE|NAME] [--settle SECONDS] [--workers N] "
      "[--reprocess] [--json]",
      "Finds the orbits in the stored dual-unit samples (an orbit starts at its first\n"
      "sample, ends where the next starts or, with none after it, one orbit period\n"
      "after its start once that time has passed, and is partial when its start was not\n"
      "received), queues the accuracy job of every closed orbit whose data has not\n"
      "changed for --settle seconds and that has not yet run on its current data, and\n"
      "runs them, on --workers threads. Jobs interrupted by a crash run again. With\n"
      "--reprocess, every closed orbit's job runs again, as after a change of method\n"
      "or mission dictionary. Prints one line per orbit.");
  p.value("db", "PATH|URI",
          "the store that 'staracc ingest' filled: an SQLite file or a postgresql:// URI",
          &f.db_path);
  p.mission(&f.mission_path);
  p.value("settle", "SECONDS", "how long an orbit's data must be unchanged (default 0: archives)",
          &f.settle_text);
  p.value("workers", "N",
          "job threads (default 1); up to one per core speeds a reprocessing, each job's "
          "result is the same; 0 only queues the jobs, for staracc worker processes",
          &f.workers_text);
  p.flag("reprocess", "run every closed orbit's job again, not only those with new data",
         &f.reprocess);
  p.flag("json", "print the orbits and their jobs as JSON", &f.json_out);
  if (const auto done = p.parse_command_line(args, "staracc process")) return done;
  if (f.db_path.empty()) {
    std::fprintf(stderr, "staracc process: give --db PATH (see --help)\n");
    return kExitUsage;
  }
  return std::nullopt;
}

struct JobsRun {
  std::size_t ran = 0, failed = 0;
};

// The queued jobs, run by `workers` threads until none is left. Each thread has its own
// connection to the store: claiming a job is one atomic UPDATE, so no two threads take
// the same one, and SQLite's WAL lets them read while one writes. A job that fails is
// reported and counted; a store that fails stops every thread and ends the run. When
// stderr is a terminal, a progress line goes to it every 5 s (a log or a pipe, which
// other tools read, gets only the failures and the summary).
Result<JobsRun> run_jobs(const std::string& db_path, const mission::MissionDictionary& mission,
                         const jobs::JobOptions& options, std::size_t workers,
                         std::int64_t queued) {
  jobs::PoolOptions pool_options;
  pool_options.db = db_path;
  pool_options.job = options;
  pool_options.threads = workers;
  pool_options.until_drained = true;
  pool_options.stop_on_store_error = true;
  jobs::PoolHooks hooks;
  hooks.outcome = [](const jobs::JobOutcome& o) {
    if (!o.result) {
      std::fprintf(stderr, "staracc process: %s failed: %s\n", o.orbit_label.c_str(),
                   o.result.error().c_str());
    }
  };
  // The leases of this run's jobs renewed while it lasts (a long job, another
  // process's workers on the same store).
  auto leases = jobs::LeaseKeeper::start(db_path, mission.mission, store::kDefaultLeaseS);
  if (!leases) return leases.failure();
  const std::atomic<bool> never{false};  // a batch ends when drained or on a store error
  jobs::WorkerPool pool(pool_options, mission, hooks, never);
  pool.start();
  const bool progress = isatty(STDERR_FILENO) == 1;
  auto last_line = std::chrono::steady_clock::now();
  while (progress && !pool.finished()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (std::chrono::steady_clock::now() - last_line < std::chrono::seconds(5)) continue;
    last_line = std::chrono::steady_clock::now();
    std::fprintf(stderr, "staracc process: %zu of %lld job(s) run, %zu failed\n", pool.ran(),
                 static_cast<long long>(queued), pool.failed());
  }
  STARACC_TRY(pool.join());
  return JobsRun{pool.ran(), pool.failed()};
}

// One line per orbit, or with --json one object per orbit, on stdout.
Result<void> print_orbits(store::Store& store, const mission::MissionDictionary& mission,
                          bool json_out, const JobsRun& run) {
  auto orbits = store.orbits().all();
  if (!orbits) return orbits.failure();
  // Every unit of the mission, NEA on each axis, then the pair's aligned angle.
  std::vector<std::string> units;
  for (const auto& u : mission.units) units.push_back(u.name);
  const bool pair = !mission.unit_a().empty() && !mission.unit_b().empty();
  nlohmann::json out = nlohmann::json::array();
  if (!json_out) {
    std::string header;
    for (const std::string& u : units) {
      for (const char* axis : {" x", " y", " z"}) header += " " + pad_left(u + axis, 8);
    }
    std::printf("%6s  %6s  %-24s  %-7s  %-8s %s%s\n", "orbit", "id", "start", "partial", "job",
                header.c_str(), pair ? "   angle 3s" : "");
  }
  for (const store::OrbitRecord& o : orbits.value()) {
    auto found = store.jobs().find(o.id);
    if (!found) return found.failure();
    const std::optional<store::JobRecord>& job = found.value();
    const nlohmann::json result = job && !job->result_json.empty()
                                      ? nlohmann::json::parse(job->result_json)
                                      : nlohmann::json::object();
    const std::string state =
        job ? std::string(store::job_state_name(job->state)) : (o.complete ? "waiting" : "open");
    if (json_out) {
      out.push_back(
          {{"orbit", o.number},
           {"id", o.id},
           {"start", format_iso8601(o.start)},
           {"end", o.end ? nlohmann::json(format_iso8601(*o.end)) : nlohmann::json(nullptr)},
           {"partial", o.partial},
           {"closed", o.complete},
           {"job", state},
           {"reason", job ? job->reason : ""},
           {"result", result}});
      continue;
    }
    std::string figures;
    for (const std::string& u : units) {
      for (const char* axis : {"x", "y", "z"})
        figures += " " + pad_left(figure(result, "nea", u, axis), 8);
    }
    const std::string angle = pair ? "  " + pad_left(figure(result, "angle_aligned"), 9) : "";
    // Partial: its start not received, or less of it than the coverage rules want.
    const nlohmann::json* covered = report::find_path(result, {"coverage", "complete"});
    const bool partial = o.partial || (covered != nullptr && covered->is_boolean() && !*covered);
    std::printf("%6u  %6u  %-24s  %-7s  %-8s %s%s\n", o.number, o.id,
                format_iso8601(o.start).c_str(), partial ? "partial" : "", state.c_str(),
                figures.c_str(), angle.c_str());
  }
  if (json_out) {
    std::cout << out.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
  } else {
    std::printf("(NEA 3 sigma per unit and axis%s, arcsec; %zu job(s) run, %zu failed)\n",
                pair ? ", and the aligned inter-boresight 3 sigma" : "", run.ran, run.failed);
  }
  return {};
}

}  // namespace

int process_command(std::span<char* const> args) {
  ProcessFlags f;
  if (const auto done = parse_process_flags(args, f)) return *done;
  auto fail = [](int code, const std::string& why) {
    std::fprintf(stderr, "staracc process: %s\n", why.c_str());
    return code;
  };
  const auto settle = parse_seconds(f.settle_text, "--settle");
  if (!settle) return fail(kExitUsage, settle.error());
  const auto workers = parse_count(f.workers_text, "--workers", 0, 64);
  if (!workers) return fail(kExitUsage, workers.error());
  if (!store::is_postgres_location(f.db_path) && !std::filesystem::exists(f.db_path))
    return fail(kExitFailure, f.db_path + ": no such database (fill one with 'staracc ingest')");
  auto mission = mission::load_mission_or_default(f.mission_path);
  if (!mission) return fail(kExitFailure, mission.error());
  // Its jobs are of the mission ingested: one the store lacks is a mistake to name.
  auto store = store::Store::open(f.db_path, mission.value(), store::MissionUse::kExisting);
  if (!store) return fail(kExitFailure, store.error() + " (--mission names the dictionary)");
  const jobs::JobOptions options{settle.value(), 5.0};
  jobs::OrbitJobs orbit_jobs(store.value(), mission.value(), options);
  if (auto r = orbit_jobs.recover(); !r) return fail(kExitFailure, r.error());
  if (auto queued = orbit_jobs.schedule(unix_now()); !queued)
    return fail(kExitFailure, queued.error());
  if (f.reprocess) {
    if (auto again = store.value().jobs().queue_all_settled(settle.value(), unix_now()); !again)
      return fail(kExitFailure, again.error());
  }
  const auto counts = store.value().jobs().counts();
  if (!counts) return fail(kExitFailure, counts.error());
  const auto queued = counts.value().find(store::JobState::kQueued);
  if (workers.value() == 0) {  // staracc worker processes run them
    std::printf("%lld job(s) queued for staracc worker\n",
                static_cast<long long>(queued == counts.value().end() ? 0 : queued->second));
    return kExitOk;
  }
  const auto run = run_jobs(f.db_path, mission.value(), options, workers.value(),
                            queued == counts.value().end() ? 0 : queued->second);
  if (!run) return fail(kExitFailure, run.error());
  if (auto r = print_orbits(store.value(), mission.value(), f.json_out, run.value()); !r)
    return fail(kExitFailure, r.error());
  return run.value().failed == 0 ? kExitOk : kExitFailure;
}

}  // namespace staracc::service
