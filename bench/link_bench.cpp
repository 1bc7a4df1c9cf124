// The downlink decoder alone, on a simulated day (15 orbits, about 12 MB of CADUs with
// faults), into a sink that keeps nothing. Target (issue 3): at least 200 MB/s on one
// core.
//
//   cmake --workflow --preset release && ./build/bench/bench_link

#include <benchmark/benchmark.h>

#include "staracc/link/decoder.hpp"
#include "staracc/sim/archive.hpp"

namespace {

using namespace staracc;

struct NullSink : link::SampleSink {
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

void BM_DecodeFileChunks(benchmark::State& s) { decode(s, false, 1 << 20); }
void BM_DecodeTcpSegments(benchmark::State& s) { decode(s, false, 1448); }
void BM_DecodeRandomized(benchmark::State& s) { decode(s, true, 1 << 20); }
BENCHMARK(BM_DecodeFileChunks)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecodeTcpSegments)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecodeRandomized)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
