// SPDX-License-Identifier: Apache-2.0
// The shipped dictionaries of other missions against data nobody here wrote: CYGNSS
// FM7's real level-0 file (tests/data/cygnss-fm7, BSD licence beside it) and NOAA-20's
// attitude packet as its layout describes it.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "staracc/analysis/interval.hpp"
#include "staracc/link/decoder.hpp"
#include "staracc/link/encoder.hpp"
#include "staracc/mission/dictionary.hpp"
#include "staracc/mission/method_options.hpp"

namespace staracc::link {
namespace {

const std::string kSchema = STARACC_SCHEMA_DIR;
const std::string kData = STARACC_TEST_DATA_DIR;

std::vector<std::uint8_t> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

struct Collect final : SampleSink {
  void attitude(std::size_t, const telemetry::AttitudeSample& s) override {
    attitude_.push_back(s);
  }
  void aux(std::size_t, const telemetry::AuxSample& s) override { aux_.push_back(s); }
  void orbit_angles(std::size_t, const telemetry::OrbitAngles&) override {}
  void dual(const telemetry::DualSample&) override {}
  std::vector<telemetry::AttitudeSample> attitude_;
  std::vector<telemetry::AuxSample> aux_;
};

mission::MissionDictionary load(const std::string& name) {
  auto m = mission::load_mission(kSchema + "/" + name);
  EXPECT_TRUE(m.ok()) << m.error();
  return m.ok() ? m.value() : mission::MissionDictionary{};
}

// expected-nst.csv: CCSDSPy's decoding of the 40 NST samples.
struct ExpectedNst {
  double utc = 0;
  int att_stat = 0, op_mode = 0;
  double q[4] = {};
  double det_temp_c = 0;
};

std::vector<ExpectedNst> expected_nst() {
  std::ifstream in(kData + "/cygnss-fm7/expected-nst.csv");
  std::string line;
  std::getline(in, line);  // header
  std::vector<ExpectedNst> out;
  while (std::getline(in, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) c.push_back(cell);
    if (c.size() < 22) continue;
    ExpectedNst e;
    e.utc = std::stod(c[9]);
    e.att_stat = std::stoi(c[10]);
    e.op_mode = std::stoi(c[12]);
    for (std::size_t i = 0; i < 4; ++i) e.q[i] = std::stod(c[17 + i]);
    e.det_temp_c = std::stod(c[21]);
    out.push_back(e);
  }
  return out;
}

void expect_nst_samples(const Collect& got) {
  const auto want = expected_nst();
  ASSERT_EQ(want.size(), 40u);
  ASSERT_EQ(got.attitude_.size(), want.size());
  ASSERT_EQ(got.aux_.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    const telemetry::AttitudeSample& s = got.attitude_[i];
    EXPECT_NEAR(s.time, want[i].utc, 1e-6) << i;  // the NST's own UTC, to the µs
    // Q4 is the scalar part.
    EXPECT_NEAR(s.q.q1, want[i].q[0], 1e-12) << i;
    EXPECT_NEAR(s.q.q2, want[i].q[1], 1e-12) << i;
    EXPECT_NEAR(s.q.q3, want[i].q[2], 1e-12) << i;
    EXPECT_NEAR(s.q.q0, want[i].q[3], 1e-12) << i;
    EXPECT_EQ(s.valid, want[i].att_stat == 0) << i;
    EXPECT_EQ(s.mode, want[i].op_mode) << i;
    EXPECT_NEAR(got.aux_[i].detector_temp_c.value_or(-999), want[i].det_temp_c, 1e-9) << i;
    if (i > 0) {
      EXPECT_NEAR(s.time - got.attitude_[i - 1].time, 1.0, 1e-4) << i;  // 1 Hz
    }
  }
}

TEST(CygnssNst, TheRealLevel0FileGivesTheNstSamplesAsCcsdspyDecodesThem) {
  const mission::MissionDictionary m = load("cygnss-nst.json");
  EXPECT_EQ(m.input, mission::Input::kPackets);
  Collect got;
  Decoder d(m, got);
  d.push(file_bytes(kData + "/cygnss-fm7/CYGNSS_F7_L0_2022_086_10_15_V01_F__first101pkts.tlm"));
  d.finish();
  expect_nst_samples(got);
  const LinkCounters& c = d.counters();
  EXPECT_EQ(c.bytes, 14820u);
  std::uint64_t all = 0;
  for (std::uint64_t n : c.packets_by_apid) all += n;
  EXPECT_EQ(all, 101u);
  EXPECT_EQ(c.packets_by_apid[384], 4u);
  EXPECT_EQ(c.packets_by_apid[391], 1u);
  EXPECT_EQ(c.packets_by_apid[393], 40u);
  EXPECT_EQ(c.packets_by_apid[394], 39u);
  EXPECT_EQ(c.packets_by_apid[1313], 9u);
  EXPECT_EQ(c.packets, 40u);
  EXPECT_EQ(c.unknown_apid, 61u);
  // The three APIDs whose count steps by 10 (384: 5380, 5390, 5400, 5410): each jump
  // is a gap of 9 packets, three jumps each.
  EXPECT_EQ(c.sequence_gaps_by_apid[384], 3u);
  EXPECT_EQ(c.sequence_gaps_by_apid[386], 3u);
  EXPECT_EQ(c.sequence_gaps_by_apid[392], 3u);
  EXPECT_EQ(c.sequence_gaps, 9u);
  EXPECT_EQ(c.packets_missing, 81u);
  EXPECT_EQ(c.bad_length + c.bad_packet_headers + c.truncated_packets, 0u);
}

TEST(CygnssNst, TheSamePacketsWrappedInCadusGiveTheSameSamples) {
  mission::MissionDictionary m = load("cygnss-nst.json");
  m.input = mission::Input::kCadu;
  m.frames.spacecraft_id = 247;
  m.frames.frame_length = 1115;
  const auto l0 =
      file_bytes(kData + "/cygnss-fm7/CYGNSS_F7_L0_2022_086_10_15_V01_F__first101pkts.tlm");
  std::vector<std::uint8_t> cadus;
  FrameEncoder frames(
      m, [&](std::span<const std::uint8_t> c) { cadus.insert(cadus.end(), c.begin(), c.end()); });
  for (std::size_t pos = 0; pos + 6 <= l0.size();) {
    const std::size_t total = 7 + ((std::size_t{l0[pos + 4]} << 8) | l0[pos + 5]);
    frames.add(1, std::span(l0).subspan(pos, total));
    pos += total;
  }
  frames.flush(1);
  Collect got;
  Decoder d(m, got);
  // In odd chunks, as a TCP link delivers them.
  for (std::size_t i = 0; i < cadus.size(); i += 777)
    d.push(std::span(cadus).subspan(i, std::min<std::size_t>(777, cadus.size() - i)));
  d.finish();
  expect_nst_samples(got);
  EXPECT_EQ(d.counters().crc_errors, 0u);
}

TEST(Noaa20, AnAttitudePacketWrittenByHandFromItsLayoutDecodes) {
  const mission::MissionDictionary m = load("noaa20-attitude.json");
  ASSERT_EQ(m.packets.size(), 1u);
  std::vector<std::uint8_t> p(71, 0);
  // Primary header: version 0, telemetry, secondary header, APID 11; 71 - 7 = 64.
  const std::vector<std::uint8_t> header = {0x08, 0x0B, 0xC0, 0x01, 0x00, 0x40};
  std::copy(header.begin(), header.end(), p.begin());
  // Attitude time at 47: day 0x5BA3 (2022-03-25), 43,200,250 ms, 125 µs.
  const std::vector<std::uint8_t> cds = {0x5B, 0xA3, 0x02, 0x93, 0x2E, 0xFA, 0x00, 0x7D};
  std::copy(cds.begin(), cds.end(), p.begin() + 47);
  // Q1..Q4 at 55: 0.5, -0.5, 0.5, 0.5 as float32 big-endian (0x3F000000, 0xBF000000).
  const std::vector<std::uint8_t> q = {0x3F, 0, 0, 0, 0xBF, 0, 0, 0, 0x3F, 0, 0, 0, 0x3F, 0, 0, 0};
  std::copy(q.begin(), q.end(), p.begin() + 55);
  p[14] = 159;
  Collect got;
  Decoder d(m, got);
  d.push(p);
  d.finish();
  ASSERT_EQ(got.attitude_.size(), 1u);
  const telemetry::AttitudeSample& s = got.attitude_[0];
  EXPECT_DOUBLE_EQ(s.time, 1648209600.250125);  // 2022-03-25T12:00:00.250125Z
  EXPECT_EQ(s.q.q0, 0.5);                       // Q4, the scalar
  EXPECT_EQ(s.q.q1, 0.5);
  EXPECT_EQ(s.q.q2, -0.5);
  EXPECT_EQ(s.q.q3, 0.5);
  EXPECT_TRUE(s.valid);  // "always"
  EXPECT_TRUE(got.aux_.empty());
}

TEST(Noaa20, TwoHoursAtOneHertzFromTheEncoderAreAnalysedAsOneUnit) {
  const mission::MissionDictionary m = load("noaa20-attitude.json");
  PacketEncoder enc(m);
  std::vector<std::uint8_t> l0;
  const double t0 = 1648209600.0;
  std::uint64_t state = 12345;
  auto noise = [&] {  // a small deterministic jitter, about 1e-6 rad
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return (static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5) * 4e-6;
  };
  for (int k = 0; k < 7200; ++k) {
    const double a = 0.001 * k + noise();  // a slow rotation about z
    telemetry::AttitudeSample s;
    s.time = t0 + k;
    s.q = {std::cos(a / 2), noise(), noise(), std::sin(a / 2)};
    s.valid = true;
    const auto p = enc.attitude(0, s);
    l0.insert(l0.end(), p.begin(), p.end());
  }
  Collect got;
  Decoder d(m, got);
  d.push(l0);
  d.finish();
  ASSERT_EQ(got.attitude_.size(), 7200u);
  EXPECT_NEAR(got.attitude_[10].time, t0 + 10, 1e-6);
  analysis::IntervalInput in;
  in.units.push_back({"ATTITUDE", got.attitude_, {}});
  in.unit_a = m.unit_a();
  in.unit_b = m.unit_b();
  const analysis::MethodOptions o = mission::method_options(m);
  EXPECT_EQ(o.units.at("ATTITUDE").window, 160u);  // 160 s at 1 s
  const analysis::IntervalResult r = analysis::analyze_interval(in, o);
  ASSERT_EQ(r.units.size(), 1u);
  EXPECT_TRUE(r.units[0].nea.outcome.ok) << r.units[0].nea.outcome.reason;
  EXPECT_EQ(r.units[0].preparation.used, 7200u);  // every sample valid and tracking
  EXPECT_TRUE(r.units[0].total.outcome.ok) << r.units[0].total.outcome.reason;
  EXPECT_FALSE(r.angle.outcome.ok);  // one unit: no inter-boresight angle
}

}  // namespace
}  // namespace staracc::link
