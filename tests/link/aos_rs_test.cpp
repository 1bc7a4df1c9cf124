// SPDX-License-Identifier: Apache-2.0
// AOS transfer frames (CCSDS 732.0-B) and Reed-Solomon (255,223) codeblocks (CCSDS
// 131.0-B), alone and together, clean and with symbol errors.

#include <gtest/gtest.h>

#include <random>

#include "staracc/link/counters_json.hpp"
#include "staracc/link/decoder.hpp"
#include "staracc/link/encoder.hpp"
#include "staracc/sim/archive.hpp"

namespace staracc::link {
namespace {

using mission::FrameType;
using mission::MissionDictionary;

struct Collector : SampleSink {
  std::vector<telemetry::AttitudeSample> att;
  std::size_t aux_ = 0, angles = 0, duals = 0;
  void attitude(std::size_t, const telemetry::AttitudeSample& s) override { att.push_back(s); }
  void aux(std::size_t, const telemetry::AuxSample&) override { ++aux_; }
  void orbit_angles(std::size_t, const telemetry::OrbitAngles&) override { ++angles; }
  void dual(const telemetry::DualSample&) override { ++duals; }
};

MissionDictionary with_frames(FrameType type, unsigned interleave, std::size_t frame_length) {
  MissionDictionary m = mission::default_mission().value();
  m.frames.type = type;
  m.frames.frame_length = frame_length;
  if (type == FrameType::kAos) {
    m.frames.spacecraft_id = 0xA5;  // AOS ids are 8 bits
    m.frames.idle_vc = 63;
    m.frames.insert_zone = 4;
    m.frames.ocf = true;
  }
  m.frames.rs_interleave = interleave;
  m.frames.rs_virtual_fill =
      interleave == 0 ? 0 : static_cast<unsigned>(223 - frame_length / interleave);
  m.frames.fecf = interleave == 0;  // a FECF, or Reed-Solomon without one
  return m;
}

const sim::SimulatedData& data() {
  static const sim::SimulatedData d = sim::simulate(sim::pujiang1_scenario(0.05, 9));
  return d;
}

std::vector<std::uint8_t> cadus(const MissionDictionary& m) {
  std::vector<std::uint8_t> bytes;
  sim::write_archive(data(), m, {}, [&](std::span<const std::uint8_t> b) {
    bytes.insert(bytes.end(), b.begin(), b.end());
  });
  return bytes;
}

Collector decode(const MissionDictionary& m, std::span<const std::uint8_t> bytes,
                 LinkCounters* counters = nullptr) {
  Collector c;
  Decoder d(m, c);
  for (std::size_t i = 0; i < bytes.size(); i += 1000)
    d.push(bytes.subspan(i, std::min<std::size_t>(1000, bytes.size() - i)));
  d.finish();
  if (counters != nullptr) *counters = d.counters();
  return c;
}

std::size_t attitude_samples() {
  std::size_t n = 0;
  for (const auto& u : data().units) n += u.attitude.size();
  return n;
}

TEST(Aos, AnAosFrameWrittenByHandDecodes) {
  MissionDictionary m = with_frames(FrameType::kAos, 0, 120);
  m.frames.insert_zone = 0;
  m.frames.ocf = false;
  std::vector<std::uint8_t> cadu = {0x1A, 0xCF, 0xFC, 0x1D};
  // Version 01, spacecraft 0xA5, VC 1: 01 101001 | 01 000001; count 0x000102; signalling.
  const std::vector<std::uint8_t> header = {0x69, 0x41, 0x00, 0x01, 0x02, 0x00};
  cadu.insert(cadu.end(), header.begin(), header.end());
  cadu.push_back(0x00);  // M_PDU header: first header pointer 0
  cadu.push_back(0x00);
  PacketEncoder enc(m);
  telemetry::AttitudeSample s;
  s.time = 1767225600.5;
  s.q = {1, 0, 0, 0};
  s.valid = true;
  s.mode = 2;
  const auto packet = enc.attitude(0, s);
  cadu.insert(cadu.end(), packet.begin(), packet.end());
  // An idle packet to the end of the packet zone (120 - 6 - 2 - 2 bytes in all).
  const std::size_t idle = 120 - 6 - 2 - 2 - packet.size();
  std::vector<std::uint8_t> idle_packet(idle, 0x55);
  idle_packet[0] = 0x07;
  idle_packet[1] = 0xFF;
  idle_packet[2] = 0xC0;
  idle_packet[3] = 0x00;
  idle_packet[4] = static_cast<std::uint8_t>((idle - 7) >> 8);
  idle_packet[5] = static_cast<std::uint8_t>(idle - 7);
  cadu.insert(cadu.end(), idle_packet.begin(), idle_packet.end());
  const std::uint16_t crc = frame_crc({cadu.data() + 4, cadu.size() - 4});
  cadu.push_back(static_cast<std::uint8_t>(crc >> 8));
  cadu.push_back(static_cast<std::uint8_t>(crc));
  ASSERT_EQ(cadu.size(), 124u);
  LinkCounters c;
  const Collector got = decode(m, cadu, &c);
  ASSERT_EQ(got.att.size(), 1u);
  EXPECT_EQ(got.att[0].time, s.time);
  EXPECT_EQ(c.vc[1].frames, 1u);
  EXPECT_EQ(c.idle_packets, 1u);
  EXPECT_EQ(c.crc_errors, 0u);
}

TEST(Aos, ASimulatedArchiveInAosFramesGivesEverySample) {
  const MissionDictionary m = with_frames(FrameType::kAos, 0, 1115);
  LinkCounters c;
  const Collector got = decode(m, cadus(m), &c);
  EXPECT_EQ(got.att.size(), attitude_samples());
  EXPECT_EQ(c.crc_errors + c.bad_frame_header + c.reassembly_errors, 0u);
  EXPECT_GT(c.idle_frames, 0u);  // on VC 63
  EXPECT_EQ(c.vc[1].gaps, 0u);
}

TEST(ReedSolomon, CleanCodeblocksOfEveryDepthAndAVirtualFillDecode) {
  for (const auto& [type, depth, length] : {std::tuple{FrameType::kTm, 1u, std::size_t{223}},
                                            {FrameType::kTm, 4u, 892},
                                            {FrameType::kAos, 5u, 1115},
                                            {FrameType::kAos, 8u, 1784},
                                            {FrameType::kTm, 2u, 400}}) {
    MissionDictionary m = with_frames(type, depth, length);
    LinkCounters c;
    const Collector got = decode(m, cadus(m), &c);
    EXPECT_EQ(got.att.size(), attitude_samples()) << depth << " " << length;
    EXPECT_GT(c.rs_codeblocks, 0u);
    EXPECT_EQ(c.rs_corrected_symbols, 0u);
    EXPECT_EQ(c.rs_uncorrectable, 0u);
  }
}

// Symbol errors in one interleaved codeword of every codeblock: 16 are corrected, 17
// are past the code's reach and the frame is dropped, counted, never stored.
TEST(ReedSolomon, SixteenSymbolErrorsPerCodewordAreCorrectedAndSeventeenAreNot) {
  MissionDictionary m = with_frames(FrameType::kAos, 4, 892);
  m.frames.randomized = true;
  const std::size_t block = 4 + m.frames.codeblock_length();
  const std::vector<std::uint8_t> clean = cadus(m);
  ASSERT_EQ(clean.size() % block, 0u);
  const std::size_t blocks = clean.size() / block;
  std::mt19937 rng(5);
  auto corrupt = [&](int errors) {
    std::vector<std::uint8_t> b = clean;
    for (std::size_t k = 0; k < blocks; ++k) {
      // Codeword 2 of each codeblock: symbols 2, 6, 10, ... of it.
      std::vector<std::size_t> symbols(223 + 32);
      for (std::size_t i = 0; i < symbols.size(); ++i) symbols[i] = i;
      std::shuffle(symbols.begin(), symbols.end(), rng);
      for (int e = 0; e < errors; ++e) {
        b[k * block + 4 + symbols[static_cast<std::size_t>(e)] * 4 + 2] ^= 0x5A;
      }
    }
    return b;
  };
  LinkCounters c16;
  const Collector got16 = decode(m, corrupt(16), &c16);
  EXPECT_EQ(got16.att.size(), attitude_samples());
  EXPECT_EQ(c16.rs_corrected_symbols, 16 * blocks);
  EXPECT_EQ(c16.rs_uncorrectable, 0u);
  LinkCounters c17;
  const Collector got17 = decode(m, corrupt(17), &c17);
  EXPECT_EQ(c17.rs_uncorrectable, blocks);
  EXPECT_EQ(c17.cadus, 0u);
  EXPECT_TRUE(got17.att.empty());
  const auto why = why_no_samples(c17, m);
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("failed Reed-Solomon decoding"), std::string::npos) << *why;
}

}  // namespace
}  // namespace staracc::link
