// SPDX-License-Identifier: Apache-2.0
// Every figure against the simulator's per-orbit truth (issue #30; docs/methods.md,
// "Validation"): over SEEDS seeds of each scenario, one orbit each with systematic
// errors drawn per seed (Scenario::vary_systematics 0.3), how often each figure's 95 %
// interval holds the truth of what it estimates, and how far its value is from it.
//
//   cmake --workflow --preset release && build/bench/validate_intervals [SEEDS]
//
// SEEDS defaults to 200. One line per scenario and figure: the coverage of the
// interval, the median and the 5th and 95th percentiles of value / truth, and how
// many orbits had no figure (a null, or only an upper bound).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "staracc/analysis/catalogue.hpp"
#include "staracc/analysis/interval.hpp"
#include "staracc/analysis/series.hpp"
#include "staracc/analysis/total_error.hpp"
#include "staracc/sim/scenario.hpp"

namespace {

using staracc::analysis::Axes;
using staracc::analysis::Bounds;
using staracc::analysis::Figure;
using staracc::analysis::IntervalResult;
using staracc::sim::OrbitTruth;
using staracc::sim::OrbitUnitTruth;
using staracc::sim::Scenario;

struct ScenarioCase {
  const char* name;
  std::function<void(Scenario&)> set;
};

// The scenarios, each on top of PuJiang-1's.
std::vector<ScenarioCase> scenarios() {
  return {
      {"nominal", [](Scenario&) {}},
      {"noisy CCD (x2)",
       [](Scenario& s) {
         auto& n = s.trackers[1].noise_arcsec;
         n = {2 * n.x, 2 * n.y, 2 * n.z};
       }},
      {"rate swing 0.6 %", [](Scenario& s) { s.pitch_rate_swing = 0.006; }},
      {"slow 3\" at 900 s",
       [](Scenario& s) {
         for (auto& t : s.trackers) {
           t.slow_error_arcsec = {3, 3, 21};
           t.slow_error_period_s = 900;
         }
       }},
      {"slow 3\" at 3000 s",
       [](Scenario& s) {
         for (auto& t : s.trackers) {
           t.slow_error_arcsec = {3, 3, 21};
           t.slow_error_period_s = 3000;
         }
       }},
      {"Gauss-Markov 2\" 600 s",
       [](Scenario& s) {
         for (auto& t : s.trackers) {
           t.gauss_markov_arcsec = {2, 2, 14};
           t.gauss_markov_tau_s = 600;
         }
       }},
      {"thermal 0", [](Scenario& s) { s.trackers[1].thermal_error_arcsec = 0; }},
      {"thermal 10\"", [](Scenario& s) { s.trackers[1].thermal_error_arcsec = 10; }},
      {"few stars (5)",
       [](Scenario& s) {
         for (auto& t : s.trackers) t.mean_attitude_stars = 5;
       }},
      {"gaps (20 min)",
       [](Scenario& s) {
         for (auto& t : s.trackers) t.invalid.push_back({2400, 3600});
       }},
  };
}

// One figure's tally over the orbits.
struct Tally {
  std::size_t held = 0, with_interval = 0, none = 0;
  std::vector<double> ratio;
  void add(std::optional<double> value, std::optional<Bounds> b, double truth) {
    if (!value) {
      ++none;
      if (b) {
        ++with_interval;
        if (b->lower <= truth && truth <= b->upper) ++held;
      }
      return;
    }
    if (truth > 0) ratio.push_back(*value / truth);
    if (b) {
      ++with_interval;
      if (b->lower <= truth && truth <= b->upper) ++held;
    }
  }
  double percentile(double p) {
    if (ratio.empty()) return NAN;
    std::sort(ratio.begin(), ratio.end());
    return ratio[static_cast<std::size_t>(p * static_cast<double>(ratio.size() - 1))];
  }
};

double of(const Axes& a, int axis) { return axis == 0 ? a.x : axis == 1 ? a.y : a.z; }

const OrbitUnitTruth* unit_truth(const OrbitTruth& o, const std::string& name) {
  for (const OrbitUnitTruth& u : o.units) {
    if (u.name == name) return &u;
  }
  return nullptr;
}

// What the sliding window passes of each unit's errors but its white noise (METHODS §3):
// the 3σ of its residuals on the same orbit simulated without white noise (the same
// seed draws the same systematic and Gauss–Markov errors, and the platform's motion is
// the same), per unit name. The window is linear in small errors, so the white noise
// adds g·white² to it.
std::vector<std::pair<std::string, Axes>> passed_by_window(const Scenario& sc,
                                                           const IntervalResult& r) {
  Scenario quiet = sc;
  for (auto& t : quiet.trackers) t.noise_arcsec = {0, 0, 0};
  const staracc::sim::SimulatedData d = staracc::sim::simulate(quiet);
  std::vector<std::pair<std::string, Axes>> out;
  for (const auto& u : d.units) {
    const auto opts = r.options.for_unit(u.name);
    const auto prepared = staracc::analysis::prepare_series(u.attitude, opts.series);
    const auto t = staracc::analysis::total_error(prepared, opts.total);
    out.emplace_back(u.name, t.total);
  }
  return out;
}

// What each figure estimates, from the orbit's truth (docs/methods.md, "Validation").
// Unset where the figure has no truth here.
std::optional<double> truth_of(const std::string& figure, const OrbitTruth& o,
                               const IntervalResult& r,
                               const std::vector<std::pair<std::string, Axes>>& passed,
                               const std::string& unit, int axis) {
  std::optional<double> in_band;
  for (const auto& [name, a] : passed) {
    if (name == unit) in_band = of(a, axis);
  }
  const OrbitUnitTruth* u = unit_truth(o, unit);
  const double sqrt2 = std::numbers::sqrt2;
  if (figure == "nea" || figure == "nea_detrended")
    return u ? std::optional(sqrt2 * of(u->white_3sigma, axis)) : std::nullopt;
  if (figure == "nea_white") return u ? std::optional(of(u->white_3sigma, axis)) : std::nullopt;
  if (figure == "lsfe_corrected" || figure == "lsfe") return in_band;
  if (figure == "total") {
    for (const auto& ur : r.units) {
      if (ur.name == unit && u && in_band) {
        return std::sqrt(ur.total.white_gain * std::pow(of(u->white_3sigma, axis), 2) +
                         *in_band * *in_band);
      }
    }
    return std::nullopt;
  }
  if (figure == "full_band") return u ? std::optional(of(u->total_3sigma, axis)) : std::nullopt;
  if (figure == "relative") return of(o.relative_3sigma, axis);
  if (figure == "angle_aligned") return o.angle_error_3sigma_arcsec;
  if (figure == "orbit_amplitude") return o.orbit_amplitude_arcsec;
  return std::nullopt;
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 200;
  if (seeds < 1) {
    std::fprintf(stderr, "usage: validate_intervals [SEEDS]\n");
    return 2;
  }
  std::printf("%-22s %-26s %8s %9s %7s %7s %7s %6s\n", "scenario", "figure", "orbits", "coverage",
              "p5", "median", "p95", "none");
  for (const ScenarioCase& c : scenarios()) {
    std::vector<std::pair<std::string, Tally>> tallies;
    auto tally = [&](const std::string& key) -> Tally& {
      for (auto& [k, t] : tallies) {
        if (k == key) return t;
      }
      tallies.emplace_back(key, Tally{});
      return tallies.back().second;
    };
    for (int k = 0; k < seeds; ++k) {
      // Just under an orbit, so that the data hold one orbit and no read of the next.
      Scenario sc = staracc::sim::pujiang1_scenario(0.9995, 50000 + static_cast<std::uint64_t>(k));
      sc.vary_systematics = 0.3;
      c.set(sc);
      const staracc::sim::SimulatedData d = staracc::sim::simulate(sc);
      staracc::analysis::IntervalInput in;
      in.units = d.units;
      in.dual = d.dual;
      const IntervalResult r = staracc::analysis::analyze_interval(in);
      const OrbitTruth& o = d.truth.orbits.front();
      const auto passed = passed_by_window(sc, r);
      for (const Figure& f : staracc::analysis::figures()) {
        std::vector<std::string> units;
        if (f.scope == staracc::analysis::FigureScope::kPair) {
          units = {""};
        } else {
          units = {"APS", "CCD"};
        }
        for (const std::string& unit : units) {
          for (int axis = 0; axis < (f.per_axis ? 3 : 1); ++axis) {
            const std::string a = f.per_axis ? std::string(1, "xyz"[axis]) : "";
            const auto truth = truth_of(std::string(f.name), o, r, passed, unit, axis);
            if (!truth) continue;
            const std::string key =
                std::string(f.name) + (unit.empty() ? "" : " " + unit) + (a.empty() ? "" : " " + a);
            tally(key).add(f.value(r, unit, a), f.bounds(r, unit, a), *truth);
          }
        }
      }
    }
    for (auto& [key, t] : tallies) {
      const double coverage = t.with_interval ? 100.0 * static_cast<double>(t.held) /
                                                    static_cast<double>(t.with_interval)
                                              : NAN;
      std::printf("%-22s %-26s %8d %8.1f%% %7.3f %7.3f %7.3f %6zu\n", c.name, key.c_str(), seeds,
                  coverage, t.percentile(0.05), t.percentile(0.5), t.percentile(0.95), t.none);
    }
    std::fflush(stdout);
  }
  return 0;
}
