// SPDX-License-Identifier: Apache-2.0
// What the alert rules add to each orbit's job: one orbit's result through every rule,
// each (rule, subject) step one IMMEDIATE transaction on a file store, and the
// delivery thread's look for due notifications with a backlog in the outbox.
//
//   cmake --workflow --preset release && ./build/bench/bench_alerts

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "staracc/alerts/engine.hpp"
#include "staracc/jobs/orbit_jobs.hpp"
#include "staracc/report/json.hpp"
#include "staracc/sim/scenario.hpp"

namespace {

using namespace staracc;

analysis::IntervalResult one_orbit_result() {
  const sim::SimulatedData d = sim::simulate(sim::pujiang1_scenario(1.0, 1));
  analysis::IntervalInput in;
  in.units = d.units;
  in.dual = d.dual;
  return analysis::analyze_interval(in);
}

struct TempStore {
  TempStore() {
    dir = std::filesystem::temp_directory_path() /
          ("staracc-bench-alerts-" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    store.emplace(store::Store::open((dir / "b.db").string()).value());
  }
  ~TempStore() {
    store.reset();
    std::filesystem::remove_all(dir);
  }
  std::filesystem::path dir;
  std::optional<store::Store> store;
};

void BM_AlertsOfOneOrbit(benchmark::State& state) {
  const mission::MissionDictionary mission = mission::default_mission().value();
  alerts::AlertConfig config = alerts::default_alert_config(mission);
  config.webhooks = {"http://127.0.0.1:9/hook"};
  const alerts::AlertEngine engine(config, mission);
  const analysis::IntervalResult result = one_orbit_result();
  TempStore t;
  std::uint32_t orbit = 0;
  std::size_t transitions = 0;
  for (auto _ : state) {
    auto r = engine.on_orbit(t.store->alerts(), ++orbit, 2e9, result, 2e9);
    transitions += r.value().size();
  }
  state.counters["rules_x_subjects"] =
      static_cast<double>(alerts::orbit_observations(result, "APS-CCD", 25.91).size());
  state.counters["transitions"] = static_cast<double>(transitions);
}
BENCHMARK(BM_AlertsOfOneOrbit)->Unit(benchmark::kMillisecond);

void BM_DueDeliveriesWithABacklog(benchmark::State& state) {
  const mission::MissionDictionary mission = mission::default_mission().value();
  alerts::AlertConfig config = alerts::default_alert_config(mission);
  config.webhooks = {"http://127.0.0.1:9/a", "http://127.0.0.1:9/b"};
  const alerts::AlertEngine engine(config, mission);
  TempStore t;
  telemetry::LinkCounters bad, good;
  bad.cadus = good.cadus = 1000;
  bad.crc_errors = 50;
  // Open and clear state.range(0) times: 2 notifications each to both URLs.
  for (int i = 0; i < state.range(0); ++i) {
    (void)engine.on_link_ingest(t.store->alerts(), "link", bad, 2e9);
    (void)engine.on_link_ingest(t.store->alerts(), "link", good, 2e9);
  }
  for (auto _ : state) benchmark::DoNotOptimize(t.store->outbox().due(2e9, ""));
  state.counters["pending"] =
      static_cast<double>(t.store->outbox().counts().value()[store::DeliveryState::kPending]);
}
BENCHMARK(BM_DueDeliveriesWithABacklog)->Arg(1000)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
