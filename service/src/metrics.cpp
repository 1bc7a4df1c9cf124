// SPDX-License-Identifier: Apache-2.0
#include "metrics.hpp"

#include <dirent.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.hpp"
#include "staracc/report/json.hpp"

namespace staracc::service {

void write_build_info(api::Exposition& out, const mission::MissionDictionary& mission) {
  out.family("staracc_build_info", "gauge", "The running build's version and mission, as labels.");
  out.sample("staracc_build_info", {{"version", kVersion}, {"mission", mission.mission}}, 1);
}

namespace {

// Resident and virtual size in bytes from /proc/self/statm (pages).
std::optional<std::pair<double, double>> memory_bytes() {
  FILE* f = std::fopen("/proc/self/statm", "r");
  if (f == nullptr) return std::nullopt;
  unsigned long size = 0, resident = 0;
  const int n = std::fscanf(f, "%lu %lu", &size, &resident);
  std::fclose(f);
  if (n != 2) return std::nullopt;
  const auto page = static_cast<double>(sysconf(_SC_PAGESIZE));
  return std::pair{static_cast<double>(resident) * page, static_cast<double>(size) * page};
}

std::optional<double> open_descriptors() {
  DIR* d = opendir("/proc/self/fd");
  if (d == nullptr) return std::nullopt;
  double n = 0;
  while (const dirent* e = readdir(d)) {
    if (e->d_name[0] != '.') ++n;
  }
  closedir(d);
  return n - 1;  // less the descriptor reading the directory
}

}  // namespace

void write_process_metrics(api::Exposition& out, double started_unix) {
  if (const auto mem = memory_bytes()) {
    out.family("process_resident_memory_bytes", "gauge", "Resident memory size in bytes.");
    out.sample("process_resident_memory_bytes", mem->first);
    out.family("process_virtual_memory_bytes", "gauge", "Virtual memory size in bytes.");
    out.sample("process_virtual_memory_bytes", mem->second);
  }
  rusage u{};
  if (getrusage(RUSAGE_SELF, &u) == 0) {
    const auto seconds = [](const timeval& t) {
      return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_usec) * 1e-6;
    };
    out.family("process_cpu_seconds_total", "counter", "User and system CPU time in seconds.");
    out.sample("process_cpu_seconds_total", seconds(u.ru_utime) + seconds(u.ru_stime));
  }
  if (const auto fds = open_descriptors()) {
    out.family("process_open_fds", "gauge", "Open file descriptors.");
    out.sample("process_open_fds", *fds);
  }
  rlimit l{};
  if (getrlimit(RLIMIT_NOFILE, &l) == 0) {
    out.family("process_max_fds", "gauge", "The limit of open file descriptors.");
    out.sample("process_max_fds", static_cast<double>(l.rlim_cur));
  }
  out.family("process_start_time_seconds", "gauge", "When the process started, unix seconds.");
  out.sample("process_start_time_seconds", started_unix);
}

std::optional<store::JobRecord> newest_covered(const std::vector<store::JobRecord>& done) {
  for (const store::JobRecord& job : done) {
    const nlohmann::json r = nlohmann::json::parse(job.result_json, nullptr, false);
    if (!r.is_object()) continue;
    const nlohmann::json* complete = report::find_path(r, {"coverage", "complete"});
    if (complete == nullptr || !complete->is_boolean() || complete->get<bool>()) return job;
  }
  return std::nullopt;
}

void write_orbit_figures(api::Exposition& out, const std::optional<store::JobRecord>& job,
                         const std::optional<store::OrbitRecord>& orbit) {
  if (!job) return;
  const nlohmann::json r = nlohmann::json::parse(job->result_json, nullptr, false);
  if (!r.is_object()) return;
  out.family("staracc_last_orbit_number", "gauge",
             "The on-board number of the newest closed orbit whose accuracy job is done and "
             "whose coverage is complete: the orbit of every staracc_orbit_* gauge.");
  out.sample("staracc_last_orbit_number", orbit ? orbit->number : 0);
  out.family("staracc_last_orbit_id", "gauge",
             "That orbit's id in the store (/api/v1/orbits/@ID): numbers may repeat.");
  out.sample("staracc_last_orbit_id", job->orbit_id);
  if (orbit) {
    out.family("staracc_last_orbit_start_timestamp_seconds", "gauge",
               "When that orbit started, unix seconds.");
    out.sample("staracc_last_orbit_start_timestamp_seconds", orbit->start);
  }
  if (orbit && orbit->end) {
    out.family("staracc_last_orbit_end_timestamp_seconds", "gauge",
               "When that orbit ended, unix seconds.");
    out.sample("staracc_last_orbit_end_timestamp_seconds", *orbit->end);
  }
  // Each axis of an {x, y, z} object as a sample; null figures are skipped.
  const auto per_axis = [&](const std::string& unit, const char* figure,
                            const nlohmann::json* axes) {
    if (axes == nullptr || !axes->is_object()) return;
    for (const char* axis : {"x", "y", "z"}) {
      if (const auto v = report::number_at(*axes, {axis})) {
        out.sample("staracc_orbit_figure_arcsec",
                   {{"unit", unit}, {"axis", axis}, {"figure", figure}}, *v);
      }
    }
  };
  out.family(
      "staracc_orbit_figure_arcsec", "gauge",
      "Accuracy figures of the orbit of staracc_last_orbit_id, 3 sigma in arcseconds, per unit "
      "and sensor axis (docs/methods.md).");
  if (const nlohmann::json* units = report::find_path(r, {"units"}); units && units->is_object()) {
    for (const auto& [unit, u] : units->items()) {
      for (const char* figure : {"nea", "nea_white", "nea_detrended", "total", "lsfe"})
        per_axis(unit, figure, report::find_path(u, {figure}));
    }
  }
  if (const nlohmann::json* split = report::find_path(r, {"relative", "per_unit"});
      split && split->is_object()) {
    for (const auto& [unit, axes] : split->items()) per_axis(unit, "full_band", &axes);
  }
  if (const nlohmann::json* a = report::find_path(r, {"angle"}); a && a->is_object()) {
    out.family(
        "staracc_orbit_angle_arcsec", "gauge",
        "The inter-boresight angle of the orbit of staracc_last_orbit_id, arcseconds: its 3 sigma "
        "raw and aligned, and the orbit-period term's amplitude.");
    const std::pair<const char*, std::optional<double>> figures[] = {
        {"angle_3sigma", report::number_at(*a, {"angle_3sigma"})},
        {"aligned_3sigma", report::number_at(*a, {"aligned", "angle_3sigma"})},
        {"orbit_amplitude", report::number_at(*a, {"orbit_amplitude_arcsec"})},
    };
    for (const auto& [figure, v] : figures) {
      if (v) out.sample("staracc_orbit_angle_arcsec", {{"figure", figure}}, *v);
    }
  }
}

}  // namespace staracc::service
