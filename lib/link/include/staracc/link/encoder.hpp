// SPDX-License-Identifier: Apache-2.0
#pragma once
// The ground-side inverse of the decoder: samples to space packets, packets to TM
// frames and CADUs, exactly as the ICD lays them out. For the simulator's archives and
// for byte-exact decoder tests.

#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "staracc/link/ccsds.hpp"
#include "staracc/link/decoder.hpp"
#include "staracc/mission/dictionary.hpp"
#include "staracc/telemetry/samples.hpp"

namespace staracc::link {

class PacketEncoder {
 public:
  explicit PacketEncoder(const mission::MissionDictionary& mission);

  // Whole space packets laid out as the dictionary says. Values are rounded to the
  // field's resolution; status fields get a raw value for which the packet's rule
  // says what the sample says.
  std::vector<std::uint8_t> attitude(std::size_t unit, const telemetry::AttitudeSample& s);
  std::vector<std::uint8_t> aux(std::size_t unit, const telemetry::AuxSample& s);
  std::vector<std::uint8_t> orbit_angles(std::size_t unit, const telemetry::OrbitAngles& s);
  std::vector<std::uint8_t> dual(const telemetry::DualSample& s);
  // A packet of an APID the mission does not describe (another subsystem's).
  std::vector<std::uint8_t> other(std::uint16_t apid, double time, std::size_t user_data_length);

 private:
  struct Status {
    bool valid = false, valid_a = false, valid_b = false;
  };
  const mission::PacketLayout& layout(mission::PacketKind kind, std::size_t unit) const;
  std::vector<std::uint8_t> build(const mission::PacketLayout& layout, double time,
                                  const std::array<double, mission::kRoleCount>& values,
                                  const Status& status);
  std::vector<std::uint8_t> header(std::uint16_t apid, std::size_t length, bool secondary_header);

  const mission::MissionDictionary& mission_;
  std::array<std::uint16_t, 2048> sequence_{};
};

// Packs packets into TM or AOS frames per virtual channel and hands out whole CADUs
// (marker and codeblock: the frame, its Reed-Solomon check symbols where the mission
// has them, randomised when it says so).
class FrameEncoder {
 public:
  using CaduSink = std::function<void(std::span<const std::uint8_t> cadu)>;
  FrameEncoder(const mission::MissionDictionary& mission, CaduSink sink);

  void add(std::uint8_t vc, std::span<const std::uint8_t> packet);
  // Fills the VC's open frame with an idle packet and sends it.
  void flush(std::uint8_t vc);
  void idle_frame();
  // A frame of another spacecraft, which the decoder must count and drop.
  void foreign_frame(std::uint16_t spacecraft_id);

 private:
  struct OpenFrame {
    std::vector<std::uint8_t> data;
    std::uint16_t fhp = kFhpNoPacketStart;
    std::uint32_t count = 0;
  };
  void send(std::uint8_t vc, std::uint16_t scid, std::span<const std::uint8_t> data,
            std::uint16_t fhp, std::uint32_t vc_count);

  const mission::MissionDictionary& mission_;
  CaduSink sink_;
  std::size_t data_length_;
  std::vector<std::uint8_t> pn_;
  std::array<OpenFrame, 64> open_;
  std::uint8_t master_count_ = 0;
};

}  // namespace staracc::link
