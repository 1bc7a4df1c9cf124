// SPDX-License-Identifier: Apache-2.0
#pragma once
// What the rules see and decide, as pure functions: the values of an orbit's result
// for each rule and subject, and the step of a (rule, subject) given its track, its
// open alert and a new value (docs/alerts.md, "Lifecycle").

#include <optional>
#include <string>
#include <vector>

#include "staracc/alerts/rules.hpp"
#include "staracc/analysis/interval.hpp"
#include "staracc/analysis/uncertainty.hpp"
#include "staracc/store/alert_records.hpp"

namespace staracc::alerts {

// One value of one rule for one subject ("APS x", "APS", "APS-CCD", a link, "jobs").
struct Observation {
  std::string rule, subject;
  std::string axis;  // the threshold it is held against ("" for single-limit rules)
  double value = 0;
  std::string note;  // added to the alert's message (a failed job's orbit and reason)
  // A figure's 95 % interval, where it has one: what a kInterval rule decides on.
  std::optional<analysis::Bounds> interval;
};

// The values of every orbit rule in an orbit's result; a figure that could not be
// made gives no observation, so it moves nothing. `pair` is the subject of the
// inter-boresight rules ("APS-CCD").
std::vector<Observation> orbit_observations(const analysis::IntervalResult& result,
                                            const std::string& pair, double nominal_angle_deg);

// The step of a (rule, subject) for a new value:
// - not open: out of limits counts up the breach streak, anything else resets it; it
//   opens when the streak reaches the rule's persistence;
// - open: within the clear value counts up the clear streak and it clears when that
//   reaches clear_after; otherwise the streak resets and the alert is updated, and
//   escalated when the value passes the critical limit (it never de-escalates);
// - a kInterval rule with the value's `interval` judges the interval instead: out of
//   limits where its near bound is past the limit (lower > limit for a rule above),
//   within where its far bound is inside the limit (upper < limit: below it with
//   confidence, the interval being the hysteresis), critical where the near bound
//   is past the critical limit; the message gives the interval;
// - an orbit at or before the newest one evaluated (late data, reprocessing) changes
//   nothing: the streaks count consecutive orbits in order.
// `shelved` keeps an escalation from being pushed; opening and clearing always are.
store::AlertWrite decide_step(const Rule& rule, const Threshold& threshold,
                              const store::AlertTrack& track, const store::AlertRecord* open,
                              double value, std::optional<std::uint32_t> orbit, bool shelved,
                              const std::string& subject,
                              std::optional<double> orbit_start = std::nullopt,
                              const std::optional<analysis::Bounds>& interval = std::nullopt);

}  // namespace staracc::alerts
