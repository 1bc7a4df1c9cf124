// SPDX-License-Identifier: Apache-2.0
#include "staracc/sim/archive.hpp"

#include <random>

#include "staracc/core/ensure.hpp"

#include "staracc/link/ccsds.hpp"
#include "staracc/link/encoder.hpp"

namespace staracc::sim {
namespace {

constexpr std::uint8_t kAocsVc = 1;
constexpr std::uint8_t kOtherVc = 0;
constexpr std::uint16_t kOtherApid = 0x050;  // a power-subsystem packet, unknown to us

// Applies the faults to the CADU stream on its way out; remembers one CADU so that the
// last can be cut short at the end.
class FaultyLink {
 public:
  FaultyLink(const ArchiveOptions& o, const ByteSink& out, ArchiveStats& stats, bool randomized)
      : options_(o),
        out_(out),
        stats_(stats),
        rng_(o.seed ^ 0x5eedULL),
        header1_mask_(randomized ? link::pseudo_random_sequence(2)[1] : 0) {}

  void cadu(std::span<const std::uint8_t> c) {
    if (!held_.empty()) emit(held_);
    held_.assign(c.begin(), c.end());
  }

  void finish() {
    if (held_.empty()) return;
    if (options_.faults) {
      // The station stopped recording mid-CADU.
      out_(std::span<const std::uint8_t>(held_).first(held_.size() / 2));
      stats_.bytes += held_.size() / 2;
      stats_.truncated_last = true;
    } else {
      emit(held_);
    }
    held_.clear();
  }

 private:
  void emit(std::vector<std::uint8_t>& c) {
    const std::uint64_t i = index_++;
    if (options_.faults && i > 0) {
      if (i % 157 == 40) {
        ++stats_.dropped;
        if (vc_of(c) == kAocsVc) ++stats_.dropped_aocs;
        return;
      }
      if (i % 131 == 50) {
        std::uniform_int_distribution<int> len(17, 200), byte(0, 255);
        std::vector<std::uint8_t> garbage(static_cast<std::size_t>(len(rng_)));
        for (auto& g : garbage) g = static_cast<std::uint8_t>(byte(rng_));
        garbage[0] = 0x00;  // never a marker at the start, so the count stays exact
        out_(garbage);
        stats_.bytes += garbage.size();
        ++stats_.garbage_insertions;
      }
      if (i % 101 == 30) {
        c[4 + 500] ^= 0x40;  // a bit error inside the frame: its CRC fails
        ++stats_.corrupted;
        if (vc_of(c) == kAocsVc) ++stats_.corrupted_aocs;
      }
    }
    out_(c);
    stats_.bytes += c.size();
    ++stats_.cadus;
  }

  // Header byte 1 of the frame (after the marker) holds the VC id, randomised or not.
  unsigned vc_of(const std::vector<std::uint8_t>& c) const {
    return (static_cast<unsigned>(c[5] ^ header1_mask_) >> 1) & 7u;
  }

  const ArchiveOptions& options_;
  const ByteSink& out_;
  ArchiveStats& stats_;
  std::mt19937_64 rng_;
  std::vector<std::uint8_t> held_;
  std::uint64_t index_ = 0;
  std::uint8_t header1_mask_;
};

}  // namespace

Result<void> check_archive_mission(const SimulatedData& data,
                                   const mission::MissionDictionary& mission) {
  for (const analysis::UnitInput& u : data.units) {
    const auto i = mission.unit_index(u.name);
    if (!i)
      return make_error("the mission dictionary '" + mission.mission + "' has no unit " + u.name +
                        " to simulate");
    if (mission.packet_of(mission::PacketKind::kAttitude, *i) == nullptr)
      return make_error("the mission dictionary has no attitude packet of unit " + u.name);
  }
  return {};
}

namespace {

using PacketSink = std::function<void(std::uint8_t vc, std::span<const std::uint8_t> packet)>;

// Every packet of the data set in time order, each with the VC it travels on: per
// read, each unit's attitude, orbit-angle and aux packets, the dual-unit packet when
// its time has come, and another subsystem's packet. A kind the mission has no packet
// for is left out (a mission without dual-unit packets, METHODS §4). `after_read(k)`
// runs after read k.
void for_each_packet(const SimulatedData& data, const mission::MissionDictionary& mission,
                     ArchiveStats& stats, const PacketSink& emit,
                     const std::function<void(std::size_t)>& after_read) {
  link::PacketEncoder packets(mission);
  struct Carried {
    std::size_t index;
    bool orbit_angles, aux;
  };
  std::vector<Carried> units;
  for (const analysis::UnitInput& u : data.units) {
    const auto i = mission.unit_index(u.name);
    STARACC_ENSURE(i.has_value(), "simulated unit missing from the mission dictionary");
    units.push_back({*i, mission.packet_of(mission::PacketKind::kOrbitAngles, *i) != nullptr,
                     mission.packet_of(mission::PacketKind::kAux, *i) != nullptr});
  }
  const bool carries_dual = mission.packet_of(mission::PacketKind::kDual) != nullptr;
  const std::size_t reads = data.units.empty() ? 0 : data.units[0].attitude.size();
  std::size_t dual = 0;
  for (std::size_t k = 0; k < reads; ++k) {
    const double t_read = data.units[0].aux[k].time;
    for (std::size_t u = 0; u < data.units.size(); ++u) {
      emit(kAocsVc, packets.attitude(units[u].index, data.units[u].attitude[k]));
      stats.attitude_packets++;
      if (units[u].orbit_angles) {
        const telemetry::OrbitAngles& a = data.orbit_angles[u][k];
        emit(kAocsVc, packets.orbit_angles(units[u].index,
                                           {a.time, a.roll_deg, a.pitch_deg, a.yaw_deg, a.valid}));
        stats.orbit_angle_packets++;
      }
      if (units[u].aux) {
        emit(kAocsVc, packets.aux(units[u].index, data.units[u].aux[k]));
        stats.aux_packets++;
      }
    }
    if (dual < data.dual.size() && data.dual[dual].time <= t_read) {
      if (carries_dual) {
        emit(kAocsVc, packets.dual(data.dual[dual]));
        stats.dual_packets++;
      }
      ++dual;
    }
    emit(kOtherVc, packets.other(kOtherApid, t_read, 40));
    stats.other_packets++;
    after_read(k);
  }
}

}  // namespace

ArchiveStats write_archive(const SimulatedData& data, const mission::MissionDictionary& mission,
                           const ArchiveOptions& options, const ByteSink& out) {
  ArchiveStats stats;
  FaultyLink faulty(options, out, stats, mission.frames.randomized);
  link::FrameEncoder frames(mission, [&](std::span<const std::uint8_t> c) { faulty.cadu(c); });
  for_each_packet(
      data, mission, stats,
      [&](std::uint8_t vc, std::span<const std::uint8_t> p) { frames.add(vc, p); },
      [&](std::size_t k) {
        if (k % 50 == 49) {
          frames.idle_frame();
          stats.idle_frames++;
        }
        if (options.faults && k % 2000 == 999) {
          frames.foreign_frame(
              static_cast<std::uint16_t>((mission.frames.spacecraft_id.value_or(0) + 1) & 0x3FF));
          stats.foreign_frames++;
        }
      });
  frames.flush(kAocsVc);
  frames.flush(kOtherVc);
  faulty.finish();
  return stats;
}

ArchiveStats write_level0(const SimulatedData& data, const mission::MissionDictionary& mission,
                          const ByteSink& out) {
  ArchiveStats stats;
  for_each_packet(
      data, mission, stats,
      [&](std::uint8_t, std::span<const std::uint8_t> p) {
        out(p);
        stats.bytes += p.size();
      },
      [](std::size_t) {});
  return stats;
}

}  // namespace staracc::sim
