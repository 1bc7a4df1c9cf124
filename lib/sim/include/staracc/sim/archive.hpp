// SPDX-License-Identifier: Apache-2.0
#pragma once
// A simulated data set written as a ground-station archive: a plain stream of CADUs
// exactly as the ICD lays them out, with other subsystems' packets on VC 0, idle
// frames on VC 7 and, on request, the faults a real link has; or as a level-0 file.

#include <cstdint>
#include <functional>
#include <span>

#include "staracc/mission/dictionary.hpp"
#include "staracc/sim/scenario.hpp"

namespace staracc::sim {

struct ArchiveOptions {
  // Corrupted frames, dropped frames, garbage between CADUs, a frame of another
  // spacecraft, and a last CADU cut short.
  bool faults = false;
  std::uint64_t seed = 1;
};

// What was written, and which faults, so that tests can check the decoder's counters.
struct ArchiveStats {
  std::uint64_t cadus = 0;  // written whole (corrupted ones included)
  std::uint64_t bytes = 0;
  std::uint64_t corrupted = 0;
  std::uint64_t corrupted_aocs = 0;  // of those, frames of VC 1
  std::uint64_t dropped = 0;
  std::uint64_t dropped_aocs = 0;  // of those, frames of VC 1
  std::uint64_t garbage_insertions = 0;
  std::uint64_t foreign_frames = 0;
  std::uint64_t idle_frames = 0;
  bool truncated_last = false;
  std::uint64_t attitude_packets = 0, aux_packets = 0, orbit_angle_packets = 0, dual_packets = 0,
                other_packets = 0;
};

using ByteSink = std::function<void(std::span<const std::uint8_t>)>;

// Writes the data set in time order through `out`. Randomisation follows the mission.
// Whether `mission` can carry `data`: each simulated unit with its attitude packet.
// write_archive requires it; it writes the aux, orbit-angle and dual-unit packets the
// mission has, and leaves out those it has not.
Result<void> check_archive_mission(const SimulatedData& data,
                                   const mission::MissionDictionary& mission);

ArchiveStats write_archive(const SimulatedData& data, const mission::MissionDictionary& mission,
                           const ArchiveOptions& options, const ByteSink& out);

// The same packets as a level-0 file: space packets back to back, no frames, as NASA
// and NOAA distribute level-0 data.
ArchiveStats write_level0(const SimulatedData& data, const mission::MissionDictionary& mission,
                          const ByteSink& out);

}  // namespace staracc::sim
