// SPDX-License-Identifier: Apache-2.0
// What deciding on the interval buys (issue #30 item 3, docs/alerts.md "Deciding on the
// interval"): over 100 simulated orbits, a unit whose figure is at 97 % of its limit
// opens no alert, and one at 110 % opens within 3 orbits; deciding on the value opens
// the first on noise. The figures are the engine's own, of independently seeded orbits
// of the PuJiang-1 scenario; a unit's level is its figure's mean over the orbits, and
// the limit is set from it.

#include <gtest/gtest.h>

#include <cstdio>
#include <numeric>
#include <optional>
#include <vector>

#include "staracc/alerts/evaluate.hpp"
#include "staracc/analysis/catalogue.hpp"
#include "staracc/sim/scenario.hpp"

namespace staracc::alerts {
namespace {

using Change = store::AlertWrite::Change;

struct Reading {
  double value;
  std::optional<analysis::Bounds> interval;
};

// The results of 100 orbits, each simulated with its own seed (so its white noise is its
// own), made once for every case.
const std::vector<analysis::IntervalResult>& orbit_results() {
  static const std::vector<analysis::IntervalResult> results = [] {
    std::vector<analysis::IntervalResult> out;
    for (std::uint64_t k = 0; k < 100; ++k) {
      const sim::SimulatedData d = sim::simulate(sim::pujiang1_scenario(1.0, 1000 + k));
      analysis::IntervalInput in;
      in.units = d.units;
      in.dual = d.dual;
      out.push_back(analysis::analyze_interval(in));
    }
    return out;
  }();
  return results;
}

// A figure of one unit (ignored for the pair's) and axis on each orbit that has it.
std::vector<Reading> readings(const char* figure, const char* unit, const char* axis) {
  const analysis::Figure* f = analysis::find_figure(figure);
  std::vector<Reading> out;
  for (const analysis::IntervalResult& r : orbit_results()) {
    const std::optional<double> v = f->value(r, unit, axis);
    if (v) out.push_back({*v, f->bounds(r, unit, axis)});
  }
  return out;
}

struct Outcome {
  int opens = 0;
  std::optional<int> first_open;  // 1-based orbit
  int orbits_open = 0;
};

// The rule's defaults (persistence 2, clear after 2, clear at 0.9 of the limit) with the
// limit at level / share, run over the readings in order.
Outcome run(const std::vector<Reading>& rs, double share, Decision decide) {
  double level = 0;
  for (const Reading& r : rs) level += r.value;
  level /= static_cast<double>(rs.size());
  Rule rule;
  rule.name = "figure";
  rule.value_unit = "arcsec";
  rule.persistence = 2;
  rule.clear_after = 2;
  rule.decide = decide;
  const double limit = level / share;
  rule.thresholds[""] = {limit, 0.9 * limit, 2 * limit};
  store::AlertTrack track;
  std::optional<store::AlertRecord> open;
  Outcome o;
  for (std::size_t i = 0; i < rs.size(); ++i) {
    const auto step = decide_step(rule, rule.thresholds[""], track, open ? &*open : nullptr,
                                  rs[i].value, static_cast<std::uint32_t>(i + 1), false, "CCD x",
                                  std::nullopt, rs[i].interval);
    track = step.track;
    if (step.change == Change::kOpen) {
      open = store::AlertRecord{};
      open->severity = step.severity;
      ++o.opens;
      if (!o.first_open) o.first_open = static_cast<int>(i + 1);
    } else if (step.change == Change::kClear) {
      open.reset();
    }
    if (open) ++o.orbits_open;
  }
  return o;
}

void report(const char* figure, const char* axis, const std::vector<Reading>& rs) {
  for (const double share : {0.95, 0.97, 1.10}) {
    const Outcome by_interval = run(rs, share, Decision::kInterval);
    const Outcome by_value = run(rs, share, Decision::kValue);
    std::printf(
        "%s %s at %.0f %% of its limit over %zu orbits: by the interval %d open(s), "
        "first at orbit %d, open on %d orbits; by the value %d, first at %d, open on %d\n",
        figure, axis, 100 * share, rs.size(), by_interval.opens, by_interval.first_open.value_or(0),
        by_interval.orbits_open, by_value.opens, by_value.first_open.value_or(0),
        by_value.orbits_open);
  }
}

TEST(DecisionRates, NoAlertAtNinetySevenPercentAndOneWithinThreeOrbitsAtOneTen) {
  for (const char* figure : {"nea", "total"}) {
    const std::vector<Reading> rs = readings(figure, "CCD", "x");
    ASSERT_EQ(rs.size(), 100u) << figure;
    report(figure, "CCD x", rs);
    const Outcome quiet = run(rs, 0.97, Decision::kInterval);
    const Outcome over = run(rs, 1.10, Decision::kInterval);
    EXPECT_EQ(quiet.opens, 0) << figure;
    ASSERT_TRUE(over.first_open) << figure;
    EXPECT_LE(*over.first_open, 3) << figure;
    EXPECT_EQ(over.opens, 1) << figure;  // and it stays open
  }
}

// Where one orbit's interval is wide (the aligned angle's 88 effective samples, the
// corrected LSFE's few dozen), deciding on it never opens on noise, and is slow or
// never to open at 110 %: that needs a test over consecutive orbits (issue #30, not yet).
// Measured and printed for docs/alerts.md; what is held is that the interval opens no
// more than the value does.
TEST(DecisionRates, AWideIntervalOpensNoMoreThanTheValue) {
  struct Case {
    const char* figure;
    const char* unit;
    const char* axis;
  };
  for (const Case c : {Case{"angle_aligned", "", ""}, Case{"lsfe_corrected", "APS", "x"}}) {
    const std::vector<Reading> rs = readings(c.figure, c.unit, c.axis);
    ASSERT_GE(rs.size(), 90u) << c.figure;
    report(c.figure, c.unit, rs);
    for (const double share : {0.95, 0.97}) {
      EXPECT_EQ(run(rs, share, Decision::kInterval).opens, 0) << c.figure << " " << share;
      EXPECT_LE(run(rs, share, Decision::kInterval).orbits_open,
                run(rs, share, Decision::kValue).orbits_open);
    }
  }
}

}  // namespace
}  // namespace staracc::alerts
