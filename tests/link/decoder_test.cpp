// SPDX-License-Identifier: Apache-2.0
#include "staracc/link/decoder.hpp"

#include <gtest/gtest.h>

#include <random>

#include "staracc/link/ccsds.hpp"
#include "staracc/link/counters_json.hpp"
#include "staracc/link/encoder.hpp"
#include "staracc/sim/archive.hpp"

namespace staracc::link {
namespace {

using mission::MissionDictionary;
using mission::PacketKind;

MissionDictionary pujiang1() {
  auto m = mission::default_mission();
  EXPECT_TRUE(m.ok()) << (m.ok() ? "" : m.error());
  return m.value();
}

// Collects what the decoder gives.
struct Collector : SampleSink {
  std::vector<std::pair<std::size_t, telemetry::AttitudeSample>> att;
  std::vector<std::pair<std::size_t, telemetry::AuxSample>> aux_;
  std::vector<std::pair<std::size_t, telemetry::OrbitAngles>> ang;
  std::vector<telemetry::DualSample> dual_;
  void attitude(std::size_t u, const telemetry::AttitudeSample& s) override {
    att.emplace_back(u, s);
  }
  void aux(std::size_t u, const telemetry::AuxSample& s) override { aux_.emplace_back(u, s); }
  void orbit_angles(std::size_t u, const telemetry::OrbitAngles& s) override {
    ang.emplace_back(u, s);
  }
  void dual(const telemetry::DualSample& s) override { dual_.push_back(s); }
};

std::vector<std::uint8_t> archive(const MissionDictionary& m, const sim::SimulatedData& d,
                                  const sim::ArchiveOptions& o,
                                  sim::ArchiveStats* stats = nullptr) {
  std::vector<std::uint8_t> bytes;
  const auto s = sim::write_archive(d, m, o, [&](std::span<const std::uint8_t> b) {
    bytes.insert(bytes.end(), b.begin(), b.end());
  });
  if (stats != nullptr) *stats = s;
  return bytes;
}

TEST(Ccsds, CrcCheckValueAndPseudoRandomSequenceMatchTheIcd) {
  const std::string check = "123456789";
  EXPECT_EQ(frame_crc({reinterpret_cast<const std::uint8_t*>(check.data()), check.size()}), 0x29B1);
  EXPECT_EQ(pseudo_random_sequence(8),
            (std::vector<std::uint8_t>{0xFF, 0x48, 0x0E, 0xC0, 0x9A, 0x0D, 0x70, 0xBC}));
}

// CRC-16-CCITT of the ICD §2, bit by bit: the test's own, not the library's.
std::uint16_t crc16_by_hand(std::span<const std::uint8_t> bytes) {
  std::uint16_t crc = 0xFFFF;
  for (std::uint8_t b : bytes) {
    crc = static_cast<std::uint16_t>(crc ^ (b << 8));
    for (int i = 0; i < 8; ++i) {
      crc = static_cast<std::uint16_t>((crc & 0x8000) != 0 ? (crc << 1) ^ 0x1021 : crc << 1);
    }
  }
  return crc;
}

TEST(Decoder, ACaduWrittenByHandFromTheIcdDecodes) {
  // ICD §1–4, byte by byte: garbage, then the marker and one frame of VC 1 holding one
  // attitude packet of unit A and an idle packet filling the rest of the data field.
  std::vector<std::uint8_t> stream = {0x00, 0x13, 0x37};  // garbage before the marker
  const std::vector<std::uint8_t> frame_head = {
      0x1A, 0x52,  // version 0, spacecraft 421 (0x1A5), VC 1, no OCF
      0x00, 0x00,  // master and virtual channel frame counts
      0x18, 0x00,  // no secondary header, segment length id 0b11, first header pointer 0
  };
  // The packet's fields, a row each.
  // clang-format off
  const std::vector<std::uint8_t> attitude_packet = {
      0x09, 0x01, 0xC0, 0x00, 0x00, 0x1D,  // telemetry, secondary header, APID 0x101; 30 bytes follow
      0x30, 0xE8, 0x75, 0x80, 0x00, 0x00,  // generated 2026-01-01T00:00:00Z (CUC 820540800)
      0x30, 0xE8, 0x75, 0x7F, 0xC0, 0x00,  // exposure mid-time: 0.25 s before the second
      0x20, 0x00, 0x00, 0x00,              // q0 = 0.5 (2^29 × 2^-30)
      0xE0, 0x00, 0x00, 0x00,              // q1 = -0.5
      0x20, 0x00, 0x00, 0x00,              // q2 = 0.5
      0x20, 0x00, 0x00, 0x00,              // q3 = 0.5
      0x01,                                // valid
      0x02,                                // tracking
  };
  // clang-format on
  ASSERT_EQ(attitude_packet.size(), 36u);
  std::vector<std::uint8_t> frame = frame_head;
  frame.insert(frame.end(), attitude_packet.begin(), attitude_packet.end());
  // Idle packet (APID 0x7FF): 1016 - 36 = 980 bytes, 974 after its header (length 973).
  const std::uint8_t idle_header[] = {0x07, 0xFF, 0xC0, 0x00, 0x03, 0xCD};
  frame.insert(frame.end(), std::begin(idle_header), std::end(idle_header));
  frame.resize(6 + 1016, 0x55);
  const std::uint16_t crc = crc16_by_hand(frame);
  frame.push_back(static_cast<std::uint8_t>(crc >> 8));
  frame.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  ASSERT_EQ(frame.size(), 1024u);
  const std::uint8_t marker[] = {0x1A, 0xCF, 0xFC, 0x1D};
  stream.insert(stream.end(), std::begin(marker), std::end(marker));
  stream.insert(stream.end(), frame.begin(), frame.end());

  const MissionDictionary m = pujiang1();
  Collector c;
  Decoder dec(m, c);
  dec.push(stream);
  dec.finish();
  ASSERT_EQ(c.att.size(), 1u);
  EXPECT_EQ(c.att[0].first, 0u);  // unit A, APS
  const telemetry::AttitudeSample& a = c.att[0].second;
  EXPECT_DOUBLE_EQ(a.time, 1767225600.0 - 0.25);
  EXPECT_DOUBLE_EQ(a.q.q0, 0.5);
  EXPECT_DOUBLE_EQ(a.q.q1, -0.5);
  EXPECT_DOUBLE_EQ(a.q.q2, 0.5);
  EXPECT_DOUBLE_EQ(a.q.q3, 0.5);
  EXPECT_TRUE(a.valid);
  EXPECT_EQ(a.mode, 2);
  EXPECT_EQ(dec.counters().cadus, 1u);
  EXPECT_EQ(dec.counters().crc_errors, 0u);

  // The same frame with one bit of q0 flipped fails its CRC and gives nothing.
  std::vector<std::uint8_t> hit = stream;
  hit[3 + 4 + 6 + 12] ^= 0x01;
  Collector none;
  Decoder again(m, none);
  again.push(hit);
  again.finish();
  EXPECT_TRUE(none.att.empty());
  EXPECT_EQ(again.counters().crc_errors, 1u);
}

TEST(Decoder, ACleanArchiveGivesBackEverySampleExactly) {
  const MissionDictionary m = pujiang1();
  const sim::SimulatedData d = sim::simulate(sim::pujiang1_scenario(0.1, 3));
  sim::ArchiveStats stats;
  const auto bytes = archive(m, d, {}, &stats);
  Collector c;
  Decoder dec(m, c);
  dec.push(bytes);
  dec.finish();
  const LinkCounters& k = dec.counters();
  EXPECT_EQ(k.cadus, stats.cadus);
  EXPECT_EQ(k.crc_errors, 0u);
  EXPECT_EQ(k.sync_losses, 0u);
  EXPECT_EQ(k.vc[1].gaps, 0u);
  EXPECT_EQ(k.idle_frames, stats.idle_frames);
  EXPECT_EQ(k.unknown_apid, stats.other_packets);
  EXPECT_EQ(k.packets_by_apid[0x050], stats.other_packets);
  ASSERT_EQ(c.att.size(), stats.attitude_packets);
  ASSERT_EQ(c.dual_.size(), d.dual.size());
  EXPECT_EQ(c.aux_.size(), stats.aux_packets);
  EXPECT_EQ(c.ang.size(), stats.orbit_angle_packets);
  // Quantised to the telemetry's resolution: 2^-30 for q, 2^-16 s for time.
  const auto& in = d.units[0].attitude[10];
  const auto& out = c.att[20].second;  // APS and CCD alternate
  EXPECT_EQ(c.att[20].first, 0u);
  EXPECT_NEAR(out.time, in.time, 1.0 / 65536);
  EXPECT_NEAR(out.q.q1, in.q.q1, 1e-9);
  EXPECT_EQ(out.valid, in.valid);
  EXPECT_EQ(out.mode, 2);
  EXPECT_NEAR(c.dual_[3].arg_lat_deg, d.dual[3].arg_lat_deg, 1e-7);
  EXPECT_EQ(c.dual_[3].orbit, d.dual[3].orbit);
  EXPECT_EQ(c.aux_[4].second.stars->attitude, d.units[0].aux[2].stars->attitude);
  EXPECT_NEAR(*c.aux_[4].second.mount_temp_c, *d.units[0].aux[2].mount_temp_c, 0.005);
}

TEST(Decoder, ChunksOfAnySizeGiveTheSameResult) {
  const MissionDictionary m = pujiang1();
  const auto bytes = archive(m, sim::simulate(sim::pujiang1_scenario(0.25, 4)), {true, 4});
  auto decode = [&](auto chunker) {
    Collector c;
    Decoder dec(m, c);
    chunker(dec);
    dec.finish();
    return std::make_pair(c.att.size() + c.aux_.size() + c.ang.size() + c.dual_.size(),
                          dec.counters());
  };
  const auto whole = decode([&](Decoder& d) { d.push(bytes); });
  const auto one = decode([&](Decoder& d) {
    for (std::uint8_t b : bytes) d.push({&b, 1});
  });
  std::mt19937_64 rng(5);
  const auto random = decode([&](Decoder& d) {
    std::uniform_int_distribution<std::size_t> len(1, 3000);
    for (std::size_t i = 0; i < bytes.size();) {
      const std::size_t n = std::min(len(rng), bytes.size() - i);
      d.push({bytes.data() + i, n});
      i += n;
    }
  });
  EXPECT_GT(whole.first, 0u);
  EXPECT_GT(whole.second.crc_errors, 0u);  // the faults are in the stream
  EXPECT_GT(whole.second.sync_losses, 0u);
  for (const auto* r : {&one, &random}) {
    EXPECT_EQ(r->first, whole.first);
    EXPECT_EQ(r->second.cadus, whole.second.cadus);
    EXPECT_EQ(r->second.crc_errors, whole.second.crc_errors);
    EXPECT_EQ(r->second.sync_losses, whole.second.sync_losses);
    EXPECT_EQ(r->second.garbage_bytes, whole.second.garbage_bytes);
    EXPECT_EQ(r->second.truncated_cadus, whole.second.truncated_cadus);
    EXPECT_EQ(r->second.vc[1].frames_lost, whole.second.vc[1].frames_lost);
  }
}

TEST(Decoder, EveryFaultIsCountedAsWritten) {
  const MissionDictionary m = pujiang1();
  sim::ArchiveStats s;
  const auto bytes = archive(m, sim::simulate(sim::pujiang1_scenario(0.5, 6)), {true, 6}, &s);
  ASSERT_GT(s.corrupted, 0u);
  ASSERT_GT(s.dropped_aocs, 0u);
  ASSERT_GT(s.garbage_insertions, 0u);
  ASSERT_GT(s.foreign_frames, 0u);
  Collector c;
  Decoder dec(m, c);
  dec.push(bytes);
  dec.finish();
  const LinkCounters& k = dec.counters();
  EXPECT_EQ(k.crc_errors, s.corrupted);
  EXPECT_EQ(k.sync_losses, s.garbage_insertions);
  EXPECT_EQ(k.truncated_cadus, 1u);
  EXPECT_EQ(k.wrong_spacecraft, s.foreign_frames);
  EXPECT_EQ(k.vc[1].frames_lost, s.dropped_aocs + s.corrupted_aocs);
  EXPECT_GT(k.vc[1].packets_broken, 0u);
  EXPECT_EQ(k.cadus + k.crc_errors, s.cadus - 0);  // every whole CADU written was seen
}

TEST(Decoder, DerandomisesWhenTheMissionSaysSo) {
  MissionDictionary m = pujiang1();
  m.frames.randomized = true;
  const sim::SimulatedData d = sim::simulate(sim::pujiang1_scenario(0.02, 7));
  sim::ArchiveStats s;
  const auto bytes = archive(m, d, {}, &s);
  Collector c;
  Decoder dec(m, c);
  dec.push(bytes);
  dec.finish();
  EXPECT_EQ(dec.counters().crc_errors, 0u);
  EXPECT_EQ(c.att.size(), s.attitude_packets);
  // Read as not randomised, every frame fails its CRC.
  MissionDictionary plain = m;
  plain.frames.randomized = false;
  Collector c2;
  Decoder dec2(plain, c2);
  dec2.push(bytes);
  EXPECT_EQ(dec2.counters().cadus, 0u);
  EXPECT_TRUE(c2.att.empty());
}

TEST(Decoder, GarbageAloneDecodesToNothing) {
  const MissionDictionary m = pujiang1();
  std::vector<std::uint8_t> junk(100000);
  std::mt19937_64 rng(8);
  for (auto& b : junk) b = static_cast<std::uint8_t>(rng());
  Collector c;
  Decoder dec(m, c);
  dec.push(junk);
  dec.finish();
  EXPECT_EQ(dec.counters().cadus, 0u);
  EXPECT_EQ(dec.counters().bytes, junk.size());
}

// #28: a sample dated before the launch or beyond the clock's margin is counted, not
// given; the rest of the stream is, exactly.
TEST(Decoder, SamplesBeforeTheLaunchOrInTheFutureAreCountedNotGiven) {
  MissionDictionary m = pujiang1();
  const sim::SimulatedData d = sim::simulate(sim::pujiang1_scenario(0.1, 3));
  const auto bytes = archive(m, d, {});
  const double first = d.units[0].attitude.front().time;
  const double last = d.units[0].attitude.back().time;
  const auto count = [&](double clock) {
    Collector c;
    Decoder dec(m, c, [clock] { return clock; });
    dec.push(bytes);
    dec.finish();
    return std::pair{c, dec.counters()};
  };
  // A clock an hour after the data: everything is plausible.
  const auto [all, all_counters] = count(last + 3600);
  ASSERT_GT(all.att.size(), 100u);
  EXPECT_EQ(all_counters.before_launch + all_counters.in_future, 0u);
  // A clock two days before the data, beyond the default margin of a day: nothing is.
  const auto [none, none_counters] = count(first - 2 * 86400.0);
  EXPECT_TRUE(none.att.empty());
  EXPECT_TRUE(none.dual_.empty());
  EXPECT_TRUE(none.aux_.empty());
  EXPECT_EQ(none_counters.in_future, none_counters.packets);
  EXPECT_EQ(none_counters.before_launch, 0u);
  const auto why = why_no_samples(none_counters, m);
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find(std::to_string(none_counters.in_future) +
                      " dated more than 86400 s after this computer's clock"),
            std::string::npos)
      << *why;
  // A launch in the middle of the data: the samples before it are counted, the rest
  // given, each once.
  const double launch = first + (last - first) / 2;
  m.constants.launch_unix = launch;
  const auto [half, half_counters] = count(last + 3600);
  std::size_t before = 0;
  for (const auto& [unit, s] : all.att) before += s.time < launch ? 1 : 0;
  ASSERT_GT(before, 10u);
  EXPECT_EQ(half.att.size(), all.att.size() - before);
  for (const auto& [unit, s] : half.att) EXPECT_GE(s.time, launch);
  EXPECT_GE(half_counters.before_launch, before);
  EXPECT_EQ(half_counters.in_future, 0u);
  EXPECT_FALSE(why_no_samples(half_counters, m).has_value());  // some were plausible
  const auto [early, early_counters] = [&] {
    MissionDictionary later = m;
    later.constants.launch_unix = last + 1;  // launched after the data
    Collector c;
    Decoder dec(later, c, [last] { return last; });
    dec.push(bytes);
    dec.finish();
    return std::pair{c, dec.counters()};
  }();
  EXPECT_TRUE(early.att.empty());
  const auto early_why = why_no_samples(early_counters, m);
  ASSERT_TRUE(early_why.has_value());
  EXPECT_NE(early_why->find(std::to_string(early_counters.before_launch) +
                            " dated before the mission's launch ("),
            std::string::npos)
      << *early_why;
  std::size_t dual_before = 0;
  for (const auto& x : all.dual_) dual_before += x.time < launch ? 1 : 0;
  EXPECT_EQ(half.dual_.size(), all.dual_.size() - dual_before);
  EXPECT_EQ(half_counters.packets, all_counters.packets);  // decoded, then judged
}

}  // namespace
}  // namespace staracc::link
