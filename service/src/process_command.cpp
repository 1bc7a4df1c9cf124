// staracc process: find the orbits in a store and run the accuracy job of each.

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "options.hpp"
#include "staracc/core/time.hpp"
#include "staracc/jobs/orbit_jobs.hpp"
#include "staracc/report/json.hpp"

namespace staracc::service {
namespace {

// A headline figure from a stored result, or "-" when it is null.
std::string figure(const nlohmann::json& j, std::initializer_list<const char*> path) {
  const auto v = report::number_at(j, path);
  if (!v) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", *v);
  return b;
}

struct ProcessFlags {
  std::string db_path, mission_path, settle_text = "0";
  bool json_out = false;
};

// The flags; an exit code when the command is done (--help, a usage error).
std::optional<int> parse_process_flags(std::span<char* const> args, ProcessFlags& f) {
  OptionParser p("staracc process --db PATH [--mission FILE] [--settle SECONDS] [--json]",
                 "Finds the orbits in the stored dual-unit samples (an orbit starts at its first\n"
                 "sample, ends where the next starts, and is partial when its start was not\n"
                 "received), queues the accuracy job of every complete orbit whose data has not\n"
                 "changed for --settle seconds and that has not yet run on its current data, and\n"
                 "runs them. Jobs interrupted by a crash run again. Prints one line per orbit.");
  p.value("db", "PATH", "the SQLite store that 'staracc ingest' filled", &f.db_path);
  p.mission(&f.mission_path);
  p.value("settle", "SECONDS", "how long an orbit's data must be unchanged (default 0: archives)",
          &f.settle_text);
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

// Every job queued, one after the other; a job that fails is reported and counted, a
// store that fails ends the run.
Result<JobsRun> run_jobs(jobs::OrbitJobs& orbit_jobs) {
  JobsRun run;
  while (true) {
    auto outcome = orbit_jobs.run_next();
    if (!outcome) return Error{outcome.error()};
    if (!outcome.value()) return run;
    ++run.ran;
    if (const Result<void>& r = outcome.value()->result; !r) {
      ++run.failed;
      std::fprintf(stderr, "staracc process: orbit %u failed: %s\n", outcome.value()->orbit,
                   r.error().c_str());
    }
  }
}

// One line per orbit, or with --json one object per orbit, on stdout.
Result<void> print_orbits(store::Store& store, const mission::MissionDictionary& mission,
                          bool json_out, const JobsRun& run) {
  auto orbits = store.orbits().all();
  if (!orbits) return Error{orbits.error()};
  const std::string a = mission.unit_a(), b = mission.unit_b();
  nlohmann::json out = nlohmann::json::array();
  if (!json_out) {
    std::printf("%6s  %-24s  %-7s  %-8s  %8s %8s %8s  %8s %8s  %9s\n", "orbit", "start", "partial",
                "job", (a + " x").c_str(), (a + " y").c_str(), (a + " z").c_str(),
                (b + " x").c_str(), (b + " z").c_str(), "angle 3s");
  }
  for (const store::OrbitRecord& o : orbits.value()) {
    auto found = store.jobs().find(o.number);
    if (!found) return Error{found.error()};
    const std::optional<store::JobRecord>& job = found.value();
    const nlohmann::json result = job && !job->result_json.empty()
                                      ? nlohmann::json::parse(job->result_json)
                                      : nlohmann::json::object();
    const std::string state =
        job ? std::string(store::job_state_name(job->state)) : (o.complete ? "waiting" : "open");
    if (json_out) {
      out.push_back(
          {{"orbit", o.number},
           {"start", format_iso8601(o.start)},
           {"end", o.end ? nlohmann::json(format_iso8601(*o.end)) : nlohmann::json(nullptr)},
           {"partial", o.partial},
           {"complete", o.complete},
           {"job", state},
           {"reason", job ? job->reason : ""},
           {"result", result}});
      continue;
    }
    std::printf("%6u  %-24s  %-7s  %-8s  %8s %8s %8s  %8s %8s  %9s\n", o.number,
                format_iso8601(o.start).c_str(), o.partial ? "partial" : "", state.c_str(),
                figure(result, {"units", a.c_str(), "nea", "x"}).c_str(),
                figure(result, {"units", a.c_str(), "nea", "y"}).c_str(),
                figure(result, {"units", a.c_str(), "nea", "z"}).c_str(),
                figure(result, {"units", b.c_str(), "nea", "x"}).c_str(),
                figure(result, {"units", b.c_str(), "nea", "z"}).c_str(),
                figure(result, {"angle", "aligned", "angle_3sigma"}).c_str());
  }
  if (json_out) {
    std::cout << out.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
  } else {
    std::printf(
        "(NEA 3 sigma and aligned inter-boresight 3 sigma, arcsec; %zu job(s) run, %zu failed)\n",
        run.ran, run.failed);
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
  if (!std::filesystem::exists(f.db_path))
    return fail(kExitFailure, f.db_path + ": no such database (fill one with 'staracc ingest')");
  auto mission = mission::load_mission_or_default(f.mission_path);
  if (!mission) return fail(kExitFailure, mission.error());
  auto store = store::Store::open(f.db_path);
  if (!store) return fail(kExitFailure, store.error());
  jobs::OrbitJobs orbit_jobs(store.value(), mission.value(), {settle.value(), 5.0});
  if (auto r = orbit_jobs.recover(); !r) return fail(kExitFailure, r.error());
  if (auto queued = orbit_jobs.schedule(unix_now()); !queued)
    return fail(kExitFailure, queued.error());
  const auto run = run_jobs(orbit_jobs);
  if (!run) return fail(kExitFailure, run.error());
  if (auto r = print_orbits(store.value(), mission.value(), f.json_out, run.value()); !r)
    return fail(kExitFailure, r.error());
  return run.value().failed == 0 ? kExitOk : kExitFailure;
}

}  // namespace staracc::service
