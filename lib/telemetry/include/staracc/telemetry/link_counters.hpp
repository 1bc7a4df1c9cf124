// SPDX-License-Identifier: Apache-2.0
#pragma once
// What a link's decoder counted: bytes, CADUs, frames and packets, every fault by
// kind, and the samples it gave. The decoder fills them; the store keeps them per
// source, the link alert rules judge them, the daemon exports them.

#include <array>
#include <cstdint>

namespace staracc::telemetry {

struct VcCounters {
  std::uint64_t frames = 0;
  std::uint64_t gaps = 0;            // jumps in the VC frame count
  std::uint64_t frames_lost = 0;     // frames missing in those jumps
  std::uint64_t packets_broken = 0;  // packets dropped because a gap cut them
};

struct LinkCounters {
  std::uint64_t bytes = 0;
  std::uint64_t cadus = 0;            // markers followed by a whole frame
  std::uint64_t sync_losses = 0;      // no marker where one was expected
  std::uint64_t garbage_bytes = 0;    // bytes skipped while searching for a marker
  std::uint64_t truncated_cadus = 0;  // a CADU cut short by the next marker or the end
  std::uint64_t crc_errors = 0;
  std::uint64_t rs_codeblocks = 0;         // Reed-Solomon codeblocks decoded
  std::uint64_t rs_corrected_symbols = 0;  // symbols they corrected
  std::uint64_t rs_uncorrectable = 0;      // codeblocks beyond correction: frames dropped
  std::uint64_t wrong_spacecraft = 0;
  std::uint64_t bad_frame_header = 0;  // not the frame type's version, or a secondary header
  std::uint64_t idle_frames = 0;
  std::uint64_t frames = 0;         // good frames of this spacecraft
  std::array<VcCounters, 64> vc{};  // TM frames have 8 virtual channels, AOS frames 64
  std::uint64_t packets = 0;        // known packets decoded
  std::uint64_t idle_packets = 0;
  std::uint64_t unknown_apid = 0;
  std::uint64_t bad_length = 0;          // data length not the layout's
  std::uint64_t sequence_gaps = 0;       // jumps in a known APID's sequence count
  std::uint64_t packets_missing = 0;     // packets missing in those jumps
  std::uint64_t bad_packet_headers = 0;  // level-0 input: bytes that are no packet header
  std::uint64_t truncated_packets = 0;   // level-0 input: a packet cut short by the end
  std::uint64_t reassembly_errors = 0;   // a packet that does not end where the next frame's
                                         // first header pointer says the next one starts
  std::array<std::uint64_t, 2048> packets_by_apid{};
  std::array<std::uint64_t, 2048> sequence_gaps_by_apid{};
  std::uint64_t before_launch = 0;  // samples dated before the mission's launch: not given
  std::uint64_t in_future = 0;      // samples dated beyond the clock's margin: not given
  std::uint64_t attitude_samples = 0, aux_samples = 0, orbit_angle_samples = 0, dual_samples = 0;

  LinkCounters& operator+=(const LinkCounters& other);
  // Counters only grow: a later snapshot less an earlier one is what came between.
  LinkCounters& operator-=(const LinkCounters& other);
};

}  // namespace staracc::telemetry
