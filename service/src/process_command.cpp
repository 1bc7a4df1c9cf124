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

}  // namespace

int process_command(std::span<char* const> args) {
  std::string db_path, mission_path, settle_text = "0";
  bool json_out = false;
  OptionParser p("staracc process --db PATH [--mission FILE] [--settle SECONDS] [--json]",
                 "Finds the orbits in the stored dual-unit samples (an orbit starts at its first\n"
                 "sample, ends where the next starts, and is partial when its start was not\n"
                 "received), queues the accuracy job of every complete orbit whose data has not\n"
                 "changed for --settle seconds and that has not yet run on its current data, and\n"
                 "runs them. Jobs interrupted by a crash run again. Prints one line per orbit.");
  p.value("db", "PATH", "the SQLite store that 'staracc ingest' filled", &db_path);
  p.value("mission", "FILE", "the mission dictionary (default " + mission_path + ")",
          &mission_path);
  p.value("settle", "SECONDS", "how long an orbit's data must be unchanged (default 0: archives)",
          &settle_text);
  p.flag("json", "print the orbits and their jobs as JSON", &json_out);
  if (const auto done = p.parse_command_line(args, "staracc process")) return *done;
  if (db_path.empty()) {
    std::fprintf(stderr, "staracc process: give --db PATH (see --help)\n");
    return kExitUsage;
  }
  const auto settle_parsed = parse_seconds(settle_text, "--settle");
  if (!settle_parsed) {
    std::fprintf(stderr, "staracc process: %s\n", settle_parsed.error().c_str());
    return kExitUsage;
  }
  const double settle = settle_parsed.value();
  if (!std::filesystem::exists(db_path)) {
    std::fprintf(stderr, "staracc process: %s: no such database (fill one with 'staracc ingest')\n",
                 db_path.c_str());
    return kExitFailure;
  }
  auto mission = mission::load_mission_or_default(mission_path);
  if (!mission) {
    std::fprintf(stderr, "staracc process: %s\n", mission.error().c_str());
    return kExitFailure;
  }
  auto store = store::Store::open(db_path);
  if (!store) {
    std::fprintf(stderr, "staracc process: %s\n", store.error().c_str());
    return kExitFailure;
  }
  jobs::OrbitJobs orbit_jobs(store.value(), mission.value(), {settle, 5.0});
  if (auto r = orbit_jobs.recover(); !r) {
    std::fprintf(stderr, "staracc process: %s\n", r.error().c_str());
    return kExitFailure;
  }
  auto queued = orbit_jobs.schedule(unix_now());
  if (!queued) {
    std::fprintf(stderr, "staracc process: %s\n", queued.error().c_str());
    return kExitFailure;
  }
  std::size_t ran = 0, failed = 0;
  while (true) {
    auto outcome = orbit_jobs.run_next();
    if (!outcome) {
      std::fprintf(stderr, "staracc process: %s\n", outcome.error().c_str());
      return kExitFailure;
    }
    if (!outcome.value()) break;
    ++ran;
    if (const Result<void>& r = outcome.value()->result; !r) {
      ++failed;
      std::fprintf(stderr, "staracc process: orbit %u failed: %s\n", outcome.value()->orbit,
                   r.error().c_str());
    }
  }
  auto orbits = store.value().orbits().all();
  if (!orbits) {
    std::fprintf(stderr, "staracc process: %s\n", orbits.error().c_str());
    return kExitFailure;
  }

  nlohmann::json out = nlohmann::json::array();
  if (!json_out) {
    std::printf("%6s  %-24s  %-7s  %-8s  %8s %8s %8s  %8s %8s  %9s\n", "orbit", "start", "partial",
                "job", "APS x", "APS y", "APS z", "CCD x", "CCD z", "angle 3s");
  }
  for (const store::OrbitRecord& o : orbits.value()) {
    auto found = store.value().jobs().find(o.number);
    if (!found) {
      std::fprintf(stderr, "staracc process: %s\n", found.error().c_str());
      return kExitFailure;
    }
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
                figure(result, {"units", "APS", "nea", "x"}).c_str(),
                figure(result, {"units", "APS", "nea", "y"}).c_str(),
                figure(result, {"units", "APS", "nea", "z"}).c_str(),
                figure(result, {"units", "CCD", "nea", "x"}).c_str(),
                figure(result, {"units", "CCD", "nea", "z"}).c_str(),
                figure(result, {"angle", "aligned", "angle_3sigma"}).c_str());
  }
  if (json_out) {
    std::cout << out.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
  } else {
    std::printf(
        "(NEA 3 sigma and aligned inter-boresight 3 sigma, arcsec; %zu job(s) run, %zu failed)\n",
        ran, failed);
  }
  return failed == 0 ? kExitOk : kExitFailure;
}

}  // namespace staracc::service
