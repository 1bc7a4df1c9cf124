// SPDX-License-Identifier: Apache-2.0
// The downlink decoder alone, on a simulated day (15 orbits, about 12 MB of CADUs with
// faults), into a sink that keeps nothing. Targets: TM frames and level-0 packets at
// least 200 MB/s on one core (issues 3, 9); AOS frames with Reed-Solomon (I = 5)
// at least 30 MB/s with no errors, and their rate with 8 symbol errors per codeword.
//
//   cmake --workflow --preset release && ./build/bench/bench_link

#include <benchmark/benchmark.h>

#include <map>

#include "staracc/link/decoder.hpp"
#include "staracc/sim/archive.hpp"

namespace {

using namespace staracc;

struct NullSink : telemetry::SampleSink {
  std::uint64_t n = 0;
  void attitude(std::size_t, const telemetry::AttitudeSample&) override { ++n; }
  void aux(std::size_t, const telemetry::AuxSample&) override { ++n; }
  void orbit_angles(std::size_t, const telemetry::OrbitAngles&) override { ++n; }
  void dual(const telemetry::DualSample&) override { ++n; }
};

const mission::MissionDictionary& mission() {
  static const mission::MissionDictionary m = mission::default_mission().value();
  return m;
}

const std::vector<std::uint8_t>& day(bool randomized) {
  static std::vector<std::uint8_t> plain, random;
  auto& bytes = randomized ? random : plain;
  if (bytes.empty()) {
    mission::MissionDictionary m = mission();
    m.frames.randomized = randomized;
    const sim::SimulatedData d = sim::simulate(sim::pujiang1_scenario(15, 1));
    sim::write_archive(d, m, {true, 1}, [&](std::span<const std::uint8_t> b) {
      bytes.insert(bytes.end(), b.begin(), b.end());
    });
  }
  return bytes;
}

void decode(benchmark::State& state, bool randomized, std::size_t chunk) {
  const auto& bytes = day(randomized);
  mission::MissionDictionary m = mission();
  m.frames.randomized = randomized;
  for (auto _ : state) {
    NullSink sink;
    link::Decoder dec(m, sink);
    for (std::size_t i = 0; i < bytes.size(); i += chunk) {
      dec.push({bytes.data() + i, std::min(chunk, bytes.size() - i)});
    }
    dec.finish();
    benchmark::DoNotOptimize(sink.n);
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes.size()));
}

// A few orbits in AOS frames of 1115 bytes, Reed-Solomon I = 5 with no FECF, and
// `errors` symbol errors in each of the codeblock's five codewords.
const std::vector<std::uint8_t>& aos_rs(const mission::MissionDictionary& m, int errors) {
  static std::map<int, std::vector<std::uint8_t>> cache;
  auto& bytes = cache[errors];
  if (bytes.empty()) {
    const sim::SimulatedData d = sim::simulate(sim::pujiang1_scenario(3, 1));
    sim::write_archive(d, m, {}, [&](std::span<const std::uint8_t> b) {
      bytes.insert(bytes.end(), b.begin(), b.end());
    });
    const std::size_t block = 4 + m.frames.codeblock_length();
    for (std::size_t k = 0; k + block <= bytes.size(); k += block) {
      for (int e = 0; e < errors; ++e) {
        for (std::size_t cw = 0; cw < 5; ++cw)
          bytes[k + 4 + (7 + 29 * static_cast<std::size_t>(e)) * 5 + cw] ^= 0xA5;
      }
    }
  }
  return bytes;
}

mission::MissionDictionary aos_mission() {
  mission::MissionDictionary m = mission();
  m.frames.type = mission::FrameType::kAos;
  m.frames.spacecraft_id = 165;
  m.frames.idle_vc = 63;
  m.frames.frame_length = 1115;
  m.frames.fecf = false;
  m.frames.rs_interleave = 5;
  m.frames.rs_virtual_fill = 0;
  return m;
}

void decode_bytes(benchmark::State& state, const mission::MissionDictionary& m,
                  const std::vector<std::uint8_t>& bytes) {
  for (auto _ : state) {
    NullSink sink;
    link::Decoder dec(m, sink);
    for (std::size_t i = 0; i < bytes.size(); i += 1 << 20) {
      dec.push({bytes.data() + i, std::min<std::size_t>(1 << 20, bytes.size() - i)});
    }
    dec.finish();
    benchmark::DoNotOptimize(sink.n);
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes.size()));
}

void BM_DecodeAosReedSolomon(benchmark::State& s) {
  const auto m = aos_mission();
  decode_bytes(s, m, aos_rs(m, 0));
}
void BM_DecodeAosReedSolomon8Errors(benchmark::State& s) {
  const auto m = aos_mission();
  decode_bytes(s, m, aos_rs(m, 8));
}

// The same day's packets as a level-0 file.
void BM_DecodeLevel0Packets(benchmark::State& s) {
  static std::vector<std::uint8_t> bytes;
  mission::MissionDictionary m = mission();
  m.input = mission::Input::kPackets;
  if (bytes.empty()) {
    const sim::SimulatedData d = sim::simulate(sim::pujiang1_scenario(15, 1));
    sim::write_level0(d, m, [&](std::span<const std::uint8_t> b) {
      bytes.insert(bytes.end(), b.begin(), b.end());
    });
  }
  decode_bytes(s, m, bytes);
}

void BM_DecodeFileChunks(benchmark::State& s) { decode(s, false, 1 << 20); }
void BM_DecodeTcpSegments(benchmark::State& s) { decode(s, false, 1448); }
void BM_DecodeRandomized(benchmark::State& s) { decode(s, true, 1 << 20); }
BENCHMARK(BM_DecodeFileChunks)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecodeTcpSegments)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecodeRandomized)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecodeLevel0Packets)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecodeAosReedSolomon)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecodeAosReedSolomon8Errors)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
