// SPDX-License-Identifier: Apache-2.0
#pragma once
// The incremental downlink decoder: bytes in, in chunks of any size (a file read, a
// TCP segment, a UDP datagram), samples out. Either CADUs (sync, derandomisation, TM
// frames of CCSDS 132.0-B-3, ICD §1–2) or level-0 packets back to back, as the
// dictionary's link.input says; then space packets (CCSDS 133.0-B-2) and the mission's
// packet layouts. It holds at most two CADUs and one packet per virtual channel, so
// memory does not grow with the stream. Every fault is counted, none stops it.

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "staracc/mission/dictionary.hpp"
#include "staracc/telemetry/samples.hpp"

namespace staracc::link {

// Receives the decoded samples, in stream order. `unit` indexes mission::MissionDictionary::units.
class SampleSink {
 public:
  virtual ~SampleSink() = default;
  virtual void attitude(std::size_t unit, const telemetry::AttitudeSample& s) = 0;
  virtual void aux(std::size_t unit, const telemetry::AuxSample& s) = 0;
  virtual void orbit_angles(std::size_t unit, const telemetry::OrbitAngles& s) = 0;
  virtual void dual(const telemetry::DualSample& s) = 0;
};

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

// The receiving computer's clock, unix seconds: samples dated more than the mission's
// future_margin_s after it are not plausible. Tests give a fixed one.
using WallClock = std::function<double()>;
double system_clock_now();

class Decoder {
 public:
  Decoder(const mission::MissionDictionary& mission, SampleSink& sink,
          WallClock now = system_clock_now);
  ~Decoder();
  Decoder(const Decoder&) = delete;
  Decoder& operator=(const Decoder&) = delete;

  void push(std::span<const std::uint8_t> bytes);
  // The end of the stream: a CADU still waiting for bytes counts as truncated.
  void finish();

  const LinkCounters& counters() const;

  // The stream offset (bytes since the first push) from which decoding the same
  // stream again would emit every sample not yet emitted: the start of the earliest
  // CADU still held, or of the frame where a packet still in reassembly began. A
  // raw archive records it with each stored batch, so that a restart decodes again
  // from there and loses nothing that was received (samples before it come again
  // and are stored once: the store ignores duplicates).
  std::uint64_t resume_offset() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace staracc::link
