// SPDX-License-Identifier: Apache-2.0
#include "staracc/daemon/metrics.hpp"

#include <dirent.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "staracc/analysis/catalogue.hpp"
#include "staracc/report/json.hpp"

namespace staracc::daemon {

void write_build_info(api::Exposition& out, const std::string& version,
                      const mission::MissionDictionary& mission) {
  out.family("staracc_build_info", "gauge", "The running build's version and mission, as labels.");
  out.sample("staracc_build_info", {{"version", version}, {"mission", mission.mission}}, 1);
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

namespace {

// The HELP of each gauge the catalogue's figures name (analysis/catalogue.hpp).
constexpr std::pair<std::string_view, std::string_view> kFigureFamilies[] = {
    {"staracc_orbit_figure_arcsec",
     "Accuracy figures of the orbit of staracc_last_orbit_id, 3 sigma in arcseconds, per unit "
     "and sensor axis (docs/methods.md)."},
    {"staracc_orbit_angle_arcsec",
     "The inter-boresight angle of the orbit of staracc_last_orbit_id, arcseconds: its 3 sigma "
     "raw and aligned, and the orbit-period term's amplitude."},
};

std::string_view help_of(std::string_view family) {
  for (const auto& [name, help] : kFigureFamilies) {
    if (name == family) return help;
  }
  return "Figures of the orbit of staracc_last_orbit_id (GET /api/v1/figures).";
}

// The families the catalogue's figures name, in the catalogue's order.
std::vector<std::string_view> figure_families() {
  std::vector<std::string_view> out;
  for (const analysis::Figure& f : analysis::figures()) {
    if (!f.metric_family.empty() && std::find(out.begin(), out.end(), f.metric_family) == out.end())
      out.push_back(f.metric_family);
  }
  return out;
}

// Whether the result was made with the method a figure is of.
bool holds_method(const nlohmann::json& r, const analysis::Figure& f) {
  return r.contains(analysis::figure_section(f));
}

// What of a figure a gauge carries: the figure, or a bound of its 95 % interval.
enum class Part { kValue, kLower, kUpper };

// A bound's gauge is its figure's with "_lower"/"_upper" before the unit of measure:
// staracc_orbit_figure_lower_arcsec.
std::string family_of(std::string_view family, Part part) {
  if (part == Part::kValue) return std::string(family);
  const std::string_view unit = "_arcsec";
  const std::string_view base = family.substr(0, family.size() - unit.size());
  return std::string(base) + (part == Part::kLower ? "_lower" : "_upper") + std::string(unit);
}

std::string help_of(std::string_view family, Part part) {
  if (part == Part::kValue) return std::string(help_of(family));
  return std::string("The ") + (part == Part::kLower ? "lower" : "upper") +
         " bound of the 95 % interval of each " + std::string(family) +
         " that has one (docs/methods.md \"Uncertainty\").";
}

// One gauge's samples: each unit's figures (its own, then those from the pair's relative
// attitude) per axis, then the pair's; a figure (or bound) not in the result is skipped.
void write_family(api::Exposition& out, const nlohmann::json& r, std::string_view base, Part part) {
  const std::string name = family_of(base, part);
  const std::string_view family = name;
  std::vector<const analysis::Figure*> of;
  for (const analysis::Figure& f : analysis::figures()) {
    if (f.metric_family == base && (part == Part::kValue || !f.interval_pointer.empty()))
      of.push_back(&f);
  }
  if (of.empty()) return;
  if (std::none_of(of.begin(), of.end(),
                   [&r](const analysis::Figure* f) { return holds_method(r, *f); }))
    return;
  out.family(family, "gauge", help_of(base, part));
  const auto value = [&r, part](const analysis::Figure& f, const std::string& unit,
                                const std::string& axis) -> std::optional<double> {
    if (part == Part::kValue) return report::figure_at(r, f, unit, axis);
    const std::optional<analysis::Bounds> b = report::interval_at(r, f, unit, axis);
    if (!b) return std::nullopt;
    return part == Part::kLower ? b->lower : b->upper;
  };
  const nlohmann::json units = r.value("units", nlohmann::json::object());
  for (const auto scope : {analysis::FigureScope::kUnit, analysis::FigureScope::kUnitOfPair}) {
    for (const auto& [unit, ignored] : units.items()) {
      for (const analysis::Figure* f : of) {
        if (f->scope != scope) continue;
        for (const char* axis : {"x", "y", "z"}) {
          if (const auto v = value(*f, unit, axis))
            out.sample(family, {{"unit", unit}, {"axis", axis}, {"figure", f->metric_label}}, *v);
        }
      }
    }
  }
  for (const analysis::Figure* f : of) {
    if (f->scope != analysis::FigureScope::kPair) continue;
    if (!f->per_axis) {
      if (const auto v = value(*f, "", "")) out.sample(family, {{"figure", f->metric_label}}, *v);
      continue;
    }
    for (const char* axis : {"x", "y", "z"}) {
      if (const auto v = value(*f, "", axis))
        out.sample(family, {{"axis", axis}, {"figure", f->metric_label}}, *v);
    }
  }
}

// Every figure of the catalogue that names a gauge.
void write_figure_gauges(api::Exposition& out, const nlohmann::json& r) {
  for (const Part part : {Part::kValue, Part::kLower, Part::kUpper}) {
    for (const std::string_view family : figure_families()) write_family(out, r, family, part);
  }
}

}  // namespace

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
  write_figure_gauges(out, r);
}

}  // namespace staracc::daemon
