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
#include "staracc/telemetry/link_counters.hpp"
#include "staracc/telemetry/sample_sink.hpp"
#include "staracc/telemetry/samples.hpp"

namespace staracc::link {

// The sample sink and the counters are the telemetry module's (telemetry/sample_sink.hpp,
// telemetry/link_counters.hpp): the store and the alerts take them without the decoder.
using telemetry::LinkCounters;
using telemetry::SampleSink;
using telemetry::VcCounters;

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
