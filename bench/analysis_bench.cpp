// SPDX-License-Identifier: Apache-2.0
// The accuracy engine on one simulated PuJiang-1 orbit: 2 units × 2 851 samples at 2 s
// and 357 dual samples. Target (issue 2): the full analysis in at most 5 ms on one core.
// The process's allocator is set as staracc's is (bench_main.cpp).
//
//   cmake --workflow --preset release && ./build/bench/bench_analysis

#include <benchmark/benchmark.h>

#include "staracc/analysis/interval.hpp"
#include "staracc/sim/scenario.hpp"

namespace {

using namespace staracc;

const sim::SimulatedData& one_orbit() {
  static const sim::SimulatedData data = sim::simulate(sim::pujiang1_scenario(1.0, 1));
  return data;
}

analysis::IntervalInput input() {
  analysis::IntervalInput in;
  in.units = one_orbit().units;
  in.dual = one_orbit().dual;
  return in;
}

void BM_FullOrbitAnalysis(benchmark::State& state) {
  const analysis::IntervalInput in = input();
  for (auto _ : state) {
    analysis::IntervalResult r = analysis::analyze_interval(in);
    benchmark::DoNotOptimize(r);
  }
  state.counters["samples"] =
      static_cast<double>(in.units[0].attitude.size() + in.units[1].attitude.size());
}
BENCHMARK(BM_FullOrbitAnalysis)->Unit(benchmark::kMillisecond);

void BM_PrepareSeries(benchmark::State& state) {
  const auto& s = one_orbit().units[0].attitude;
  for (auto _ : state) benchmark::DoNotOptimize(analysis::prepare_series(s));
}
BENCHMARK(BM_PrepareSeries)->Unit(benchmark::kMicrosecond);

void BM_Nea(benchmark::State& state) {
  const auto series = analysis::prepare_series(one_orbit().units[0].attitude);
  for (auto _ : state) benchmark::DoNotOptimize(analysis::noise_equivalent_angle(series));
}
BENCHMARK(BM_Nea)->Unit(benchmark::kMicrosecond);

void BM_TotalError(benchmark::State& state) {
  const auto series = analysis::prepare_series(one_orbit().units[0].attitude);
  for (auto _ : state) benchmark::DoNotOptimize(analysis::total_error(series));
}
BENCHMARK(BM_TotalError)->Unit(benchmark::kMicrosecond);

// METHODS §7 on one orbit: both units' wide series, splines, SVD, Welch, the split.
void BM_RelativeAttitude(benchmark::State& state) {
  analysis::SeriesOptions wide;
  wide.gap_factor = 5.0;
  const auto a = analysis::prepare_series(one_orbit().units[0].attitude, wide);
  const auto b = analysis::prepare_series(one_orbit().units[1].attitude, wide);
  const analysis::Axes nea_a{5, 5, 34}, nea_b{6.4, 6.4, 42};
  for (auto _ : state) benchmark::DoNotOptimize(analysis::relative_attitude(a, b, nea_a, nea_b));
}
BENCHMARK(BM_RelativeAttitude)->Unit(benchmark::kMicrosecond);

void BM_InterBoresightAngle(benchmark::State& state) {
  const auto a = analysis::prepare_series(one_orbit().units[0].attitude);
  const auto b = analysis::prepare_series(one_orbit().units[1].attitude);
  analysis::AngleInputs in;
  in.dual = one_orbit().dual;
  in.series_a = &a;
  in.series_b = &b;
  in.aux_a = one_orbit().units[0].aux;
  in.aux_b = one_orbit().units[1].aux;
  for (auto _ : state) benchmark::DoNotOptimize(analysis::inter_boresight_angle(in));
}
BENCHMARK(BM_InterBoresightAngle)->Unit(benchmark::kMicrosecond);

}  // namespace
