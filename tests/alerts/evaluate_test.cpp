// SPDX-License-Identifier: Apache-2.0
#include "staracc/alerts/evaluate.hpp"

#include <gtest/gtest.h>

#include <limits>

#include <nlohmann/json.hpp>

namespace staracc::alerts {
namespace {

using Change = store::AlertWrite::Change;

// The state machine run over a series of values, as the store would keep it.
struct Series {
  explicit Series(Rule r) : rule(std::move(r)) {}
  Rule rule;
  store::AlertTrack track;
  std::optional<store::AlertRecord> open;
  std::vector<Change> changes;
  std::uint32_t orbit = 0;

  Change feed(double value, bool shelved = false) { return feed_at(++orbit, value, shelved); }
  // A value with its 95 % interval.
  Change feed(double value, double lower, double upper) {
    return feed_at(++orbit, value, false, analysis::Bounds{lower, upper, 100});
  }
  Change feed_at(std::uint32_t o, double value, bool shelved = false,
                 const std::optional<analysis::Bounds>& interval = std::nullopt) {
    const auto step = decide_step(rule, *rule.threshold(""), track, open ? &*open : nullptr, value,
                                  o, shelved, "APS", std::nullopt, interval);
    track = step.track;
    if (step.change == Change::kOpen) {
      open = store::AlertRecord{};
      open->severity = step.severity;
      open->peak_value = step.peak;
    } else if (step.change == Change::kClear) {
      open.reset();
    } else if (open && step.change != Change::kNone) {
      open->severity = step.severity;
      open->peak_value = step.peak;
    }
    changes.push_back(step.change);
    last = step;
    return step.change;
  }
  store::AlertWrite last;
};

Rule above_rule(int persistence, int clear_after) {
  Rule r;
  r.name = "data_gap";
  r.value_unit = "s";
  r.persistence = persistence;
  r.clear_after = clear_after;
  r.thresholds[""] = {10, 8, 20};
  return r;
}

// A figure's rule decides on its interval (issue #30 item 3): it opens where the whole
// interval is over the limit, and clears where the whole of it is below.
Rule interval_rule(Decision decide) {
  Rule r = above_rule(2, 1);
  r.name = "nea";
  r.value_unit = "arcsec";
  r.decide = decide;
  r.thresholds[""] = {5, 4.5, 10};
  return r;
}

TEST(DecideStep, AnIntervalRuleOpensWhereAllOfTheIntervalIsOverTheLimit) {
  Series r(interval_rule(Decision::kInterval));
  EXPECT_EQ(r.feed(5.2, 4.9, 5.5), Change::kNone);  // over, but not with confidence
  EXPECT_EQ(r.feed(5.2, 4.9, 5.5), Change::kNone);
  EXPECT_EQ(r.track.breach_streak, 0);
  EXPECT_EQ(r.feed(5.6, 5.1, 6.1), Change::kNone);
  EXPECT_EQ(r.feed(5.6, 5.1, 6.1), Change::kOpen);
  EXPECT_NE(r.last.message.find("APS nea 5.6 (95 % 5.1–6.1) arcsec above the limit 5 with "
                                "confidence for 2 evaluation(s)"),
            std::string::npos)
      << r.last.message;
  // Open: a value inside the clear value whose interval still reaches over the limit
  // does not clear it; one above the clear value whose interval is below the limit does.
  EXPECT_EQ(r.feed(4.4, 3.9, 5.2), Change::kUpdate);
  EXPECT_NE(r.last.message.find("not yet below the limit 5 with confidence"), std::string::npos)
      << r.last.message;
  EXPECT_EQ(r.feed(4.8, 4.5, 4.95), Change::kClear);
  EXPECT_NE(r.last.message.find("back below the limit 5 with confidence"), std::string::npos)
      << r.last.message;
  // Critical where the interval's lower bound is past the critical limit.
  EXPECT_EQ(r.feed(11, 10.5, 11.5), Change::kNone);
  EXPECT_EQ(r.feed(11, 9.5, 12.5), Change::kOpen);
  EXPECT_EQ(r.last.severity, Severity::kWarning);
  EXPECT_EQ(r.feed(11, 10.2, 11.8), Change::kEscalate);
}

TEST(DecideStep, AValueRuleJudgesTheValueWhateverItsInterval) {
  Series r(interval_rule(Decision::kValue));
  EXPECT_EQ(r.feed(5.2, 4.9, 5.5), Change::kNone);
  EXPECT_EQ(r.feed(5.2, 4.9, 5.5), Change::kOpen);
  EXPECT_EQ(r.last.message.find("95 %"), std::string::npos);
  EXPECT_EQ(r.feed(4.8, 4.5, 4.95), Change::kUpdate);  // not within the clear value 4.5
  // An interval rule given no interval (a figure without one) judges the value too.
  Series i(interval_rule(Decision::kInterval));
  EXPECT_EQ(i.feed(5.2), Change::kNone);
  EXPECT_EQ(i.feed(5.2), Change::kOpen);
}

TEST(DecideStep, OpensOnlyAfterThePersistenceInARow) {
  Series r(above_rule(3, 1));
  EXPECT_EQ(r.feed(11), Change::kNone);
  EXPECT_EQ(r.feed(12), Change::kNone);
  EXPECT_EQ(r.feed(5), Change::kNone);  // the streak is broken
  EXPECT_EQ(r.feed(11), Change::kNone);
  EXPECT_EQ(r.feed(11), Change::kNone);
  EXPECT_EQ(r.feed(13), Change::kOpen);
  EXPECT_EQ(store::severity_name(r.last.severity), "warning");
  EXPECT_TRUE(r.last.notify);
  EXPECT_EQ(r.last.message, "APS data_gap 13 s above the limit 10 for 3 evaluation(s)");
}

TEST(DecideStep, AValueHoveringAtTheLimitDoesNotFlap) {
  Series r(above_rule(1, 1));
  EXPECT_EQ(r.feed(10.5), Change::kOpen);
  // Between the clear value 8 and the limit 10: still open, updated, never cleared.
  for (double v : {9.9, 9.0, 10.1, 8.5, 9.99, 10.2}) EXPECT_EQ(r.feed(v), Change::kUpdate) << v;
  EXPECT_FALSE(r.last.notify);             // updates are not pushed
  EXPECT_EQ(r.feed(8.0), Change::kClear);  // at the clear value
  EXPECT_TRUE(r.last.notify);
  // And closed, the same hovering opens nothing until the limit is passed.
  for (double v : {9.9, 10.0, 9.5}) EXPECT_EQ(r.feed(v), Change::kNone) << v;
}

TEST(DecideStep, ClearsAfterClearAfterEvaluationsInARow) {
  Series r(above_rule(1, 3));
  EXPECT_EQ(r.feed(15), Change::kOpen);
  EXPECT_EQ(r.feed(1), Change::kUpdate);
  EXPECT_EQ(r.feed(1), Change::kUpdate);
  EXPECT_EQ(r.feed(9), Change::kUpdate);  // not within the clear value: the count starts again
  EXPECT_EQ(r.feed(1), Change::kUpdate);
  EXPECT_EQ(r.feed(1), Change::kUpdate);
  EXPECT_EQ(r.feed(1), Change::kClear);
  EXPECT_EQ(r.track.breach_streak, 0);
  EXPECT_EQ(r.track.clear_streak, 0);
}

TEST(DecideStep, EscalatesPastTheCriticalLimitOnceAndNotWhileShelvedPushed) {
  Series r(above_rule(1, 1));
  EXPECT_EQ(r.feed(12), Change::kOpen);
  EXPECT_EQ(r.feed(25), Change::kEscalate);
  EXPECT_EQ(store::severity_name(r.last.severity), "critical");
  EXPECT_EQ(r.feed(30), Change::kUpdate);  // already critical
  EXPECT_EQ(r.feed(12), Change::kUpdate);  // and it stays critical until it clears
  EXPECT_EQ(store::severity_name(r.last.severity), "critical");
  EXPECT_EQ(r.open->peak_value, 30);
  Series s(above_rule(1, 1));
  EXPECT_EQ(s.feed(12), Change::kOpen);
  EXPECT_EQ(s.feed(25, /*shelved=*/true), Change::kEscalate);
  EXPECT_FALSE(s.last.notify);
  // Opening past the critical limit opens critical.
  Series c(above_rule(1, 1));
  EXPECT_EQ(c.feed(21), Change::kOpen);
  EXPECT_EQ(store::severity_name(c.last.severity), "critical");
}

TEST(DecideStep, AnOrbitAtOrBeforeTheNewestEvaluatedChangesNothing) {
  Series r(above_rule(2, 1));
  EXPECT_EQ(r.feed_at(5, 11), Change::kNone);
  EXPECT_EQ(r.feed_at(5, 11), Change::kNone);  // the same orbit again (late data)
  EXPECT_EQ(r.feed_at(3, 11), Change::kNone);  // an older orbit
  EXPECT_EQ(r.track.breach_streak, 1);
  EXPECT_EQ(r.feed_at(6, 11), Change::kOpen);
}

TEST(DecideStep, BelowRulesLookTheOtherWay) {
  Rule rule;
  rule.name = "valid_share";
  rule.value_unit = "share";
  rule.direction = Direction::kBelow;
  rule.thresholds[""] = {0.9, 0.95, std::nullopt};
  Series r(rule);
  EXPECT_EQ(r.feed(0.97), Change::kNone);
  EXPECT_EQ(r.feed(0.5), Change::kOpen);
  EXPECT_EQ(r.feed(0.93), Change::kUpdate);
  EXPECT_EQ(r.feed(0.2), Change::kUpdate);
  EXPECT_EQ(r.open->peak_value, 0.2);  // the furthest out, here the lowest
  EXPECT_EQ(r.feed(0.95), Change::kClear);
}

TEST(OrbitObservations, ReadTheResultAndSkipWhatCouldNotBeMade) {
  analysis::IntervalResult result;
  analysis::UnitResult aps;
  aps.name = "APS";
  aps.nea.outcome.ok = true;
  aps.nea.nea = {4.0, 4.5,
                 std::numeric_limits<double>::quiet_NaN()};  // z: not finite, nothing to hold
  aps.nea.nea_white = {2.8, 3.2, 20.0};
  aps.nea.nea_detrended = {3.1, 3.3, 26.0};
  aps.total.outcome = {false, "too few samples"};  // no total, so no observation
  aps.stars.outcome.ok = true;
  aps.stars.share_ratio_at_least_070 = 0.75;
  aps.health.valid_share = 0.5;
  aps.health.mount_temp_min_c = -7.0;
  aps.health.mount_temp_max_c = 6.5;
  aps.health.longest_gap_s = 2.0;
  analysis::UnitResult ccd;  // nothing made at all: only its longest gap
  ccd.name = "CCD";
  ccd.health.longest_gap_s = 5700.0;
  result.units = {aps, ccd};
  result.angle.outcome.ok = true;
  result.angle.aligned.outcome.ok = true;
  result.angle.aligned.angle_3sigma_arcsec = 9.0;
  result.angle.aligned.mean_deg = 25.92;
  result.unit_a = "APS";
  result.unit_b = "CCD";
  result.relative.outcome.ok = true;
  result.relative.per_unit.outcome.ok = true;
  result.relative.per_unit.a = {4.5, 4.6, 31.0};
  result.relative.per_unit.b = {6.0, 6.1, 40.0};
  auto obs = orbit_observations(result, "APS-CCD", 25.91);
  auto find = [&](const std::string& rule, const std::string& subject) -> std::optional<double> {
    for (const Observation& o : obs) {
      if (o.rule == rule && o.subject == subject) return o.value;
    }
    return std::nullopt;
  };
  EXPECT_EQ(find("nea", "APS x"), 4.0);
  EXPECT_EQ(find("nea_white", "APS z"), 20.0);
  EXPECT_EQ(find("nea_detrended", "APS z"), 26.0);
  EXPECT_EQ(find("full_band", "APS z"), 31.0);
  EXPECT_EQ(find("full_band", "CCD y"), 6.1);
  EXPECT_FALSE(find("nea", "APS z"));
  EXPECT_FALSE(find("total", "APS x"));
  EXPECT_FALSE(find("lsfe", "APS x"));
  EXPECT_DOUBLE_EQ(*find("low_detection", "APS"), 0.25);
  EXPECT_EQ(find("valid_share", "APS"), 0.5);
  EXPECT_EQ(find("mount_temp_high", "APS"), 6.5);
  EXPECT_EQ(find("mount_temp_low", "APS"), -7.0);
  EXPECT_EQ(find("data_gap", "APS"), 2.0);
  EXPECT_EQ(find("angle_3sigma", "APS-CCD"), 9.0);
  EXPECT_NEAR(*find("angle_drift", "APS-CCD"), 36.0, 1e-9);
  // The unit with nothing made gives its gap and nothing else.
  result.relative.per_unit.outcome = {false, "no split"};
  obs = orbit_observations(result, "APS-CCD", 25.91);
  EXPECT_FALSE(find("full_band", "APS z"));
  std::size_t ccd_observations = 0;
  for (const Observation& o : obs)
    if (o.subject.rfind("CCD", 0) == 0) ++ccd_observations;
  EXPECT_EQ(ccd_observations, 1u);
  EXPECT_EQ(find("data_gap", "CCD"), 5700.0);
  // Without the aligned angle, no angle rule moves.
  result.angle.aligned.outcome = {false, "no unit B series"};
  EXPECT_FALSE(orbit_observations(result, "APS-CCD", 25.91).empty());
  for (const Observation& o : orbit_observations(result, "APS-CCD", 25.91))
    EXPECT_NE(o.subject, "APS-CCD");
}

// #29: orbit ids follow the order orbits arrived in. An older archive that arrives
// late has higher ids but earlier starts: by time it is older, and changes nothing.
TEST(DecideStep, AnOrbitOlderInTimeChangesNothingWhateverItsId) {
  const Rule rule = above_rule(2, 1);
  store::AlertTrack track;
  auto step = [&](std::uint32_t id, double start, double value) {
    auto w = decide_step(rule, *rule.threshold(""), track, nullptr, value, id, false, "APS", start);
    track = w.track;
    return w;
  };
  step(1, 1000.0, 11);  // orbit id 1 of January, out of limits: a streak of 1
  EXPECT_EQ(track.breach_streak, 1);
  const auto late = step(7, 500.0, 11);  // id 7, but of December
  EXPECT_EQ(late.change, Change::kNone);
  EXPECT_EQ(track.breach_streak, 1);  // not counted
  EXPECT_EQ(track.last_orbit, 1U);
  EXPECT_EQ(step(2, 2000.0, 11).change, Change::kOpen);  // January's next: the second
  EXPECT_EQ(track.last_orbit_start, 2000.0);
}

}  // namespace
}  // namespace staracc::alerts
