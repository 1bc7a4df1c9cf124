// SPDX-License-Identifier: Apache-2.0
// One orbit's whole job, as a worker runs it: claim it, read the orbit and its
// samples from a file store, run every method, write the result JSON, finish it.
// Target (issue 10): under 5 ms. BM_LoadOrbit is its read alone. The process's
// allocator is set as staracc's is.
//
//   cmake --workflow --preset release && ./build/bench/bench_jobs

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <optional>
#include <vector>

#include "staracc/jobs/orbit_jobs.hpp"
#include "staracc/link/decoder.hpp"
#include "staracc/sim/archive.hpp"
#include "staracc/sim/scenario.hpp"

namespace {

using namespace staracc;

// A store holding 3.2 simulated PuJiang-1 orbits, their orbits found and jobs queued.
struct OrbitStore {
  OrbitStore() : mission(mission::default_mission().value()) {
    dir =
        std::filesystem::temp_directory_path() / ("staracc-bench-jobs-" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    store.emplace(store::Store::open((dir / "b.db").string()).value());
    const sim::SimulatedData d = sim::simulate(sim::pujiang1_scenario(3.2, 1));
    std::vector<std::uint8_t> bytes;
    sim::write_archive(d, mission, {false, 1}, [&](std::span<const std::uint8_t> b) {
      bytes.insert(bytes.end(), b.begin(), b.end());
    });
    auto writer = store->samples().begin_ingest(mission, "b.cadu", "file", std::nullopt).value();
    link::Decoder decoder(mission, *writer);
    decoder.push(bytes);
    decoder.finish();
    (void)writer->finish(decoder.counters());
    orbit_jobs.emplace(*store, mission, jobs::JobOptions{0, 5});
    scheduled = orbit_jobs->schedule(2e9).ok();
  }
  ~OrbitStore() {
    orbit_jobs.reset();
    store.reset();
    std::filesystem::remove_all(dir);
  }
  std::filesystem::path dir;
  mission::MissionDictionary mission;
  std::optional<store::Store> store;
  std::optional<jobs::OrbitJobs> orbit_jobs;  // over `store`
  bool scheduled = false;
};

// The argument: the threads the job's two units are analysed on (1, or 2 as the
// daemon and process run a single job worker on a two-core machine).
void BM_OrbitJob(benchmark::State& state) {
  OrbitStore s;
  if (!s.scheduled) state.SkipWithError("cannot schedule");
  s.orbit_jobs->analyse_units_on(static_cast<std::size_t>(state.range(0)));
  while (true) {  // every job once, so that orbit 2's below is a reprocessing
    const auto o = s.orbit_jobs->run_next();
    if (!o || !o.value()) break;
  }
  std::size_t samples = 0;
  for (auto _ : state) {
    state.PauseTiming();
    (void)s.store->jobs().queue(2);  // a reprocessing of orbit 2
    state.ResumeTiming();
    const auto outcome = s.orbit_jobs->run_next();
    if (!outcome || !outcome.value() || !outcome.value()->result) {
      state.SkipWithError("the job did not run");
      break;
    }
  }
  const auto orbit = s.store->orbits().find(2).value();
  if (orbit)
    samples =
        s.store->samples().load_interval(orbit->start, orbit->end).value().units[0].attitude.size();
  state.counters["samples_per_unit"] = static_cast<double>(samples);
}
BENCHMARK(BM_OrbitJob)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// The job's read alone: one orbit's samples of both units and its dual-unit samples,
// into the vectors of the orbit before (as a worker reads them).
void BM_LoadOrbit(benchmark::State& state) {
  OrbitStore s;
  if (!s.scheduled) state.SkipWithError("cannot schedule");
  const auto orbit = s.store->orbits().find(2).value();
  if (!orbit || !orbit->end) {
    state.SkipWithError("no orbit 2");
    return;
  }
  analysis::IntervalInput into;
  std::size_t rows = 0;
  for (auto _ : state) {
    if (!s.store->samples().load_interval(orbit->start, *orbit->end, into)) {
      state.SkipWithError("cannot load");
      break;
    }
    rows = into.dual.size();
    for (const auto& u : into.units) rows += u.attitude.size() + u.aux.size();
  }
  state.counters["rows"] = static_cast<double>(rows);
}
BENCHMARK(BM_LoadOrbit)->Unit(benchmark::kMillisecond);

}  // namespace
