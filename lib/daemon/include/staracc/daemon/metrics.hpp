// SPDX-License-Identifier: Apache-2.0
#pragma once
// The daemon's own families of /metrics, beside the links' (links.hpp) and the API's
// (api/handler.hpp): the build, the process, and the accuracy of the latest complete
// orbit, so that Grafana can plot it and Alertmanager page on it.

#include <cstddef>
#include <optional>
#include <vector>

#include "staracc/api/prometheus.hpp"
#include "staracc/mission/dictionary.hpp"
#include "staracc/store/jobs.hpp"
#include "staracc/store/orbits.hpp"

namespace staracc::daemon {

// staracc_build_info{version, mission} 1.
void write_build_info(api::Exposition& out, const std::string& version,
                      const mission::MissionDictionary& mission);

// As Prometheus's client libraries name them: process_resident_memory_bytes,
// process_virtual_memory_bytes, process_cpu_seconds_total, process_open_fds,
// process_max_fds and process_start_time_seconds (`started_unix`, taken at start:
// the unit's ProcSubset=pid hides /proc/stat, so boot time cannot be read).
void write_process_metrics(api::Exposition& out, double started_unix);

// staracc_orbit_figure_arcsec{unit, axis, figure} from the job's stored result: per
// unit nea, nea_white, nea_detrended, total, lsfe and full_band (METHODS §7's split);
// the pair's angle_3sigma, aligned_3sigma and orbit_amplitude as
// staracc_orbit_angle_arcsec{figure}; staracc_last_orbit_number and
// staracc_last_orbit_start_timestamp_seconds and _end_. Nothing without a done job; a figure that
// is null (insufficient data) is left out, not written as zero.
void write_orbit_figures(api::Exposition& out, const std::optional<store::JobRecord>& job,
                         const std::optional<store::OrbitRecord>& orbit);

// How many of the newest done orbits /metrics looks through for one whose coverage is
// complete: the gauges never show a partial orbit's figures, and show none when every
// one of these is partial.
inline constexpr std::size_t kCoveredOrbitLookback = 32;
// The first of `done` (newest first) whose result's coverage is complete
// (docs/methods.md, "Coverage"); a result stored before coverage existed counts as
// complete. None when every one is partial.
std::optional<store::JobRecord> newest_covered(const std::vector<store::JobRecord>& done);

}  // namespace staracc::daemon
