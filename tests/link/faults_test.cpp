// SPDX-License-Identifier: Apache-2.0
// The decoder against each link fault of ICD §1–3, one at a time and together, on
// streams built byte by byte.

#include <gtest/gtest.h>

#include <set>

#include "staracc/link/ccsds.hpp"
#include "staracc/link/decoder.hpp"
#include "staracc/link/encoder.hpp"

namespace staracc::link {
namespace {

using mission::MissionDictionary;
using mission::PacketKind;

using Bytes = std::vector<std::uint8_t>;

// PuJiang-1 without its launch date: these streams are dated from the time code's
// epoch (2000), where the bytes are easiest to read; the plausibility of sample times
// is Decoder.SamplesBeforeTheLaunchOrInTheFutureAreCountedNotGiven's.
MissionDictionary mission() {
  MissionDictionary m = mission::default_mission().value();
  m.constants.launch_unix.reset();
  return m;
}

struct Count : SampleSink {
  std::vector<telemetry::AttitudeSample> att;
  void attitude(std::size_t, const telemetry::AttitudeSample& s) override { att.push_back(s); }
  void aux(std::size_t, const telemetry::AuxSample&) override {}
  void orbit_angles(std::size_t, const telemetry::OrbitAngles&) override {}
  void dual(const telemetry::DualSample&) override {}
};

telemetry::AttitudeSample sample(int i) { return {946684800.0 + 2.0 * i, {1, 0, 0, 0}, true, 2}; }

// `packets` APS attitude packets on VC 1, as a list of CADUs.
std::vector<Bytes> cadus(const MissionDictionary& m, int packets) {
  std::vector<Bytes> out;
  FrameEncoder frames(
      m, [&](std::span<const std::uint8_t> c) { out.emplace_back(c.begin(), c.end()); });
  PacketEncoder enc(m);
  for (int i = 0; i < packets; ++i) frames.add(1, enc.attitude(0, sample(i)));
  frames.flush(1);
  return out;
}

struct Decoded {
  LinkCounters c;
  std::vector<telemetry::AttitudeSample> att;
};

Decoded decode(const MissionDictionary& m, const std::vector<Bytes>& parts) {
  Count sink;
  Decoder d(m, sink);
  for (const Bytes& p : parts) d.push(p);
  d.finish();
  return {d.counters(), sink.att};
}

// 36-byte packets in 1016-byte data fields: 28.2 per frame, so packets span frames.
constexpr int kPackets = 200;

TEST(Faults, ACleanStreamDecodesEveryPacket) {
  const auto m = mission();
  const auto s = cadus(m, kPackets);
  ASSERT_EQ(s.size(), 8u);
  const Decoded d = decode(m, s);
  EXPECT_EQ(d.att.size(), static_cast<std::size_t>(kPackets));
  EXPECT_EQ(d.c.cadus, 8u);
  EXPECT_EQ(d.c.idle_packets, 1u);  // the flush
  EXPECT_EQ(d.c.sync_losses + d.c.crc_errors + d.c.vc[1].gaps + d.c.garbage_bytes, 0u);
}

TEST(Faults, AHandBuiltFrameDecodesAndTheEncoderBuildsTheSameBytes) {
  const auto m = mission();
  Bytes cadu = {0x1A, 0xCF, 0xFC, 0x1D};
  Bytes frame(1024, 0);
  // Version 0, SCID 421 = 0x1A5, VC 1, no OCF; counts 0; no secondary header,
  // segment length id 0b11, first header pointer 0.
  frame[0] = 0x1A;
  frame[1] = 0x52;
  frame[4] = 0x18;
  const Bytes packet = {0x09, 0x01, 0xC0, 0x00, 0x00, 0x1D,  // APID 0x101, 30 bytes follow
                        0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // packet time (CUC)
                        0x00, 0x00, 0x00, 0x64, 0x80, 0x00,  // exposure 100.5 s after the epoch
                        0x40, 0x00, 0x00, 0x00, 0,    0,    0, 0,
                        0,    0,    0,    0,    0,    0,    0, 0,  // q = (1, 0, 0, 0)
                        0x01, 0x02};                               // valid, tracking
  std::copy(packet.begin(), packet.end(), frame.begin() + 6);
  // The rest of the data field: one idle packet.
  const std::size_t idle_at = 6 + packet.size(), idle_len = 1016 - packet.size();
  frame[idle_at] = 0x07;
  frame[idle_at + 1] = 0xFF;
  frame[idle_at + 2] = 0xC0;
  write_u16(&frame[idle_at + 4], static_cast<std::uint16_t>(idle_len - 7));
  std::fill(frame.begin() + static_cast<std::ptrdiff_t>(idle_at + 6), frame.begin() + 1022, 0x55);
  write_u16(&frame[1022], frame_crc({frame.data(), 1022}));
  cadu.insert(cadu.end(), frame.begin(), frame.end());

  const Decoded d = decode(m, {cadu});
  ASSERT_EQ(d.att.size(), 1u);
  EXPECT_EQ(d.att[0].time, 946684900.5);
  EXPECT_EQ(d.att[0].q, (attitude::Quaternion{1, 0, 0, 0}));
  EXPECT_TRUE(d.att[0].valid);
  EXPECT_EQ(d.att[0].mode, 2);

  // The encoder writes the packet time as the exposure time; with that, it is the frame.
  Bytes built;
  FrameEncoder frames(m,
                      [&](std::span<const std::uint8_t> c) { built.assign(c.begin(), c.end()); });
  PacketEncoder enc(m);
  Bytes p = enc.attitude(0, {946684900.5, {1, 0, 0, 0}, true, 2});
  std::fill(p.begin() + 6, p.begin() + 12, 0);  // the hand-built packet time is 0
  frames.add(1, p);
  frames.flush(1);
  ASSERT_EQ(built.size(), cadu.size());
  write_u16(&built[4 + 1022], frame_crc({built.data() + 4, 1022}));
  EXPECT_EQ(built, cadu);
}

TEST(Faults, GarbageBetweenCadusIsSkippedAndCounted) {
  const auto m = mission();
  auto s = cadus(m, kPackets);
  s.insert(s.begin() + 3, Bytes(50, 0x00));
  const Decoded d = decode(m, s);
  EXPECT_EQ(d.c.sync_losses, 1u);
  EXPECT_EQ(d.c.garbage_bytes, 50u);
  EXPECT_EQ(d.att.size(), static_cast<std::size_t>(kPackets));
}

TEST(Faults, AMarkerWithABitErrorLosesThatCaduAndTheFrameCountSaysSo) {
  const auto m = mission();
  auto s = cadus(m, kPackets);
  s[3][1] ^= 0x01;
  const Decoded d = decode(m, s);
  EXPECT_EQ(d.c.sync_losses, 1u);
  EXPECT_EQ(d.c.cadus, 7u);
  EXPECT_EQ(d.c.vc[1].gaps, 1u);
  EXPECT_EQ(d.c.vc[1].frames_lost, 1u);
  EXPECT_EQ(d.c.vc[1].packets_broken, 1u);
  EXPECT_LT(d.att.size(), static_cast<std::size_t>(kPackets));
  EXPECT_GT(d.att.size(), static_cast<std::size_t>(kPackets) - 32);
}

TEST(Faults, AFrameWithACrcErrorIsDroppedAndCounted) {
  const auto m = mission();
  auto s = cadus(m, kPackets);
  s[2][600] ^= 0x10;
  const Decoded d = decode(m, s);
  EXPECT_EQ(d.c.crc_errors, 1u);
  EXPECT_EQ(d.c.sync_losses, 0u);
  EXPECT_EQ(d.c.vc[1].frames_lost, 1u);
}

TEST(Faults, ACaduCutShortMidStreamDoesNotTakeTheNextWithIt) {
  const auto m = mission();
  auto s = cadus(m, kPackets);
  s[3].resize(500);
  const Decoded d = decode(m, s);
  EXPECT_EQ(d.c.truncated_cadus, 1u);
  EXPECT_EQ(d.c.crc_errors, 0u);
  EXPECT_EQ(d.c.cadus, 7u);
  EXPECT_EQ(d.c.vc[1].frames_lost, 1u);
}

TEST(Faults, ALastCaduCutShortIsCountedAtTheEnd) {
  const auto m = mission();
  auto s = cadus(m, kPackets);
  s.back().resize(700);
  const Decoded d = decode(m, s);
  EXPECT_EQ(d.c.truncated_cadus, 1u);
  EXPECT_EQ(d.c.cadus, 7u);
}

TEST(Faults, OtherSpacecraftIdleFramesUnknownApidsAndBadLengthsAreCountedAndSkipped) {
  const auto m = mission();
  std::vector<Bytes> s;
  FrameEncoder frames(m,
                      [&](std::span<const std::uint8_t> c) { s.emplace_back(c.begin(), c.end()); });
  PacketEncoder enc(m);
  frames.add(1, enc.attitude(0, sample(0)));
  frames.add(1, enc.other(0x050, 0, 40));  // another subsystem's packet
  Bytes bad = enc.attitude(0, sample(1));  // two bytes more than the layout says
  bad.push_back(0);
  bad.push_back(0);
  write_u16(&bad[4], static_cast<std::uint16_t>(read_u16(&bad[4]) + 2));
  frames.add(1, bad);
  frames.add(1, enc.attitude(0, sample(2)));
  frames.flush(1);
  frames.idle_frame();
  frames.foreign_frame(422);
  const Decoded d = decode(m, s);
  EXPECT_EQ(d.att.size(), 2u);
  EXPECT_EQ(d.c.unknown_apid, 1u);
  EXPECT_EQ(d.c.packets_by_apid[0x050], 1u);
  EXPECT_EQ(d.c.bad_length, 1u);
  EXPECT_EQ(d.c.idle_frames, 1u);
  EXPECT_EQ(d.c.wrong_spacecraft, 1u);
  EXPECT_EQ(d.c.idle_packets, 1u);
}

TEST(Faults, AllTogether) {
  const auto m = mission();
  auto s = cadus(m, 600);                     // 22 CADUs
  s[2][600] ^= 0x10;                          // CRC error
  s[5][0] ^= 0x80;                            // bad marker
  s[9].resize(300);                           // cut short
  s.insert(s.begin() + 12, Bytes(77, 0x00));  // garbage
  s.back().resize(100);                       // last cut short
  const Decoded d = decode(m, s);
  EXPECT_EQ(d.c.crc_errors, 1u);
  EXPECT_EQ(d.c.sync_losses, 2u);  // the bad marker, the garbage
  EXPECT_EQ(d.c.truncated_cadus, 2u);
  EXPECT_EQ(d.c.garbage_bytes,
            77u + 1028);  // the garbage, and the whole CADU behind the bad marker
  EXPECT_EQ(d.c.vc[1].frames_lost, 3u);
  EXPECT_GT(d.att.size(), 400u);
}

}  // namespace
}  // namespace staracc::link

namespace staracc::link {
namespace {

// Whatever was pushed, decoding again from resume_offset() emits every sample the
// first decoder had not: a restart from a raw archive checkpoint loses nothing.
TEST(ResumeOffset, DecodingAgainFromItMissesNoSampleWhereverTheStreamWasCut) {
  const auto m = mission();
  Bytes stream;
  for (const Bytes& c : cadus(m, kPackets)) stream.insert(stream.end(), c.begin(), c.end());
  const std::size_t cadu = 4 + m.frames.frame_length;
  for (std::size_t cut : {std::size_t{0}, std::size_t{1}, std::size_t{5}, cadu - 1, cadu, cadu + 7,
                          3 * cadu + 500, stream.size() - 1, stream.size()}) {
    Count first;
    Decoder a(m, first);
    a.push({stream.data(), cut});
    const std::uint64_t resume = a.resume_offset();
    ASSERT_LE(resume, cut);
    Count second;
    Decoder b(m, second);
    b.push({stream.data() + resume, stream.size() - resume});
    b.finish();
    std::set<double> times;
    for (const auto& s : first.att) times.insert(s.time);
    for (const auto& s : second.att) times.insert(s.time);
    EXPECT_EQ(times.size(), static_cast<std::size_t>(kPackets))
        << "cut at " << cut << ", resumed at " << resume;
  }
}

TEST(ResumeOffset, IsThePushedLengthWhenNothingIsHeld) {
  const auto m = mission();
  Bytes stream;
  for (const Bytes& c : cadus(m, kPackets)) stream.insert(stream.end(), c.begin(), c.end());
  Count sink;
  Decoder d(m, sink);
  d.push(stream);
  d.finish();
  EXPECT_EQ(d.resume_offset(), stream.size());
}

}  // namespace
}  // namespace staracc::link
