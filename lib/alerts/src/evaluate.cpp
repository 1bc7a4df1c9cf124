// SPDX-License-Identifier: Apache-2.0
#include "staracc/alerts/evaluate.hpp"

#include <cmath>
#include <cstdio>

#include "staracc/analysis/catalogue.hpp"

namespace staracc::alerts {
namespace {

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

bool out_of_limits(Direction d, double value, double limit) {
  return d == Direction::kAbove ? value > limit : value < limit;
}
bool within_clear(Direction d, double value, double clear) {
  return d == Direction::kAbove ? value <= clear : value >= clear;
}

// How a new value stands against a rule's threshold, by the value or, for a kInterval
// rule given one, by its interval; and the words of the step's message.
struct Standing {
  bool out = false, critical = false, within = false;
  std::string head;    // "CCD x nea 5.6 (95 % 5.1–6.1) arcsec"
  std::string sure;    // " with confidence" where the interval decided
  std::string inside;  // where a value that clears lies
};

Standing standing(const Rule& rule, const Threshold& t, double value,
                  const std::optional<analysis::Bounds>& interval, const std::string& subject) {
  const Direction d = rule.direction;
  const bool above = d == Direction::kAbove;
  // What is held against the limits: the value, or the interval's bound nearest the
  // limit for opening and escalating and farthest for clearing.
  const bool by_interval = rule.decide == Decision::kInterval && interval.has_value();
  const double near = !by_interval ? value : above ? interval->lower : interval->upper;
  const double far = !by_interval ? value : above ? interval->upper : interval->lower;
  Standing s;
  s.out = out_of_limits(d, near, t.limit);
  s.critical = t.critical && out_of_limits(d, near, *t.critical);
  s.within = by_interval
                 ? out_of_limits(above ? Direction::kBelow : Direction::kAbove, far, t.limit)
                 : within_clear(d, value, t.clear);
  s.head = subject + " " + rule.name + " " + number_text(value) +
           (by_interval ? " (95 % " + number_text(interval->lower) + "–" +
                              number_text(interval->upper) + ")"
                        : std::string()) +
           " " + rule.value_unit;
  // "above the limit 5 with confidence": the whole interval is.
  s.sure = by_interval ? " with confidence" : "";
  // "below the limit 5 with confidence", or "within the clear value 4.5".
  s.inside = by_interval ? std::string(above ? "below" : "above") + " the limit " +
                               number_text(t.limit) + s.sure
                         : "within the clear value " + number_text(t.clear);
  return s;
}

}  // namespace

std::vector<Observation> orbit_observations(const analysis::IntervalResult& r,
                                            const std::string& pair, double nominal_angle_deg) {
  std::vector<Observation> out;
  auto add = [&](const std::string& rule, const std::string& subject, const std::string& axis,
                 std::optional<double> v,
                 const std::optional<analysis::Bounds>& interval = std::nullopt) {
    if (v && std::isfinite(*v)) out.push_back({rule, subject, axis, *v, "", interval});
  };
  // The catalogue's figures held by a rule, each axis its own subject ("APS x"); a
  // figure the method could not make gives no observation.
  auto add_figures = [&](analysis::FigureScope scope, const std::string& unit) {
    for (const analysis::Figure& f : analysis::figures()) {
      if (f.scope != scope || f.rule.empty()) continue;
      const std::string rule(f.rule);
      const std::string& whole = scope == analysis::FigureScope::kPair ? pair : unit;
      for (const std::string_view axis : analysis::figure_axes(f)) {
        const std::string a(axis);
        add(rule, a.empty() ? whole : unit + " " + a, a, f.value(r, unit, axis),
            f.bounds(r, unit, axis));
      }
    }
  };
  for (const analysis::UnitResult& u : r.units) {
    add_figures(analysis::FigureScope::kUnit, u.name);
    // Below 0.70 for this share of the orbit (METHODS §6 gives the share at least 0.70).
    if (u.stars.outcome.ok)
      add("low_detection", u.name, "", 1.0 - u.stars.share_ratio_at_least_070);
    add("valid_share", u.name, "", u.health.valid_share);
    add("mount_temp_high", u.name, "", u.health.mount_temp_max_c);
    add("mount_temp_low", u.name, "", u.health.mount_temp_min_c);
    add("data_gap", u.name, "", u.health.longest_gap_s);
  }
  // METHODS §7: each unit's share of the relative attitude, where it was split.
  for (const std::string& name : {r.unit_a, r.unit_b}) {
    if (!name.empty()) add_figures(analysis::FigureScope::kUnitOfPair, name);
  }
  add_figures(analysis::FigureScope::kPair, "");
  // Not a figure of the catalogue: the aligned mean's distance from the nominal angle.
  const analysis::AngleResult& angle = r.angle;
  if (angle.outcome.ok && angle.aligned.outcome.ok) {
    add("angle_drift", pair, "", std::abs(angle.aligned.mean_deg - nominal_angle_deg) * 3600.0);
  }
  return out;
}

store::AlertWrite decide_step(const Rule& rule, const Threshold& t, const store::AlertTrack& track,
                              const store::AlertRecord* open, double value,
                              std::optional<std::uint32_t> orbit, bool shelved,
                              const std::string& subject, std::optional<double> orbit_start,
                              const std::optional<analysis::Bounds>& interval) {
  using Change = store::AlertWrite::Change;
  store::AlertWrite step;
  step.track = track;
  step.value = value;
  step.limit = t.limit;
  // An orbit no newer than the last one evaluated changes nothing: newer by on-board
  // time where both starts are known (an older archive arriving late is older), else
  // by id.
  if (orbit && track.last_orbit) {
    const bool newer = orbit_start && track.last_orbit_start
                           ? *orbit_start > *track.last_orbit_start
                           : *orbit > *track.last_orbit;
    if (!newer) return step;
  }
  if (orbit) {
    step.track.last_orbit = orbit;
    step.track.last_orbit_start = orbit_start;
  }

  const Standing st = standing(rule, t, value, interval, subject);
  const Severity at_least = st.critical ? Severity::kCritical : rule.severity;
  const bool above = rule.direction == Direction::kAbove;
  const char* side = above ? "above" : "below";

  if (!open) {
    step.track.clear_streak = 0;
    step.track.breach_streak = st.out ? track.breach_streak + 1 : 0;
    if (step.track.breach_streak < rule.persistence) return step;
    step.change = Change::kOpen;
    step.severity = at_least;
    step.peak = value;
    step.message = st.head + " " + side + " the limit " + number_text(t.limit) + st.sure + " for " +
                   std::to_string(step.track.breach_streak) + " evaluation(s)";
    step.notify = true;
    return step;
  }
  const Severity was = open->severity;
  step.peak = above ? std::max(open->peak_value, value) : std::min(open->peak_value, value);
  if (st.within) {
    step.track.clear_streak = track.clear_streak + 1;
    step.severity = open->severity;
    if (step.track.clear_streak < rule.clear_after) {
      step.change = Change::kUpdate;
      step.message = st.head + ", " + st.inside + " for " +
                     std::to_string(step.track.clear_streak) + " of " +
                     std::to_string(rule.clear_after) + " evaluation(s)";
      return step;
    }
    step.change = Change::kClear;
    step.track = {0, 0, step.track.last_orbit, step.track.last_orbit_start};
    step.message = st.head + ", back " + st.inside;
    step.notify = true;
    return step;
  }
  step.track.clear_streak = 0;
  step.track.breach_streak = st.out ? track.breach_streak + 1 : track.breach_streak;
  if (at_least > was) {
    step.change = Change::kEscalate;
    step.severity = at_least;
    step.message =
        st.head + " " + side + " the critical limit " + number_text(*t.critical) + st.sure;
    step.notify = !shelved;
    return step;
  }
  step.change = Change::kUpdate;
  step.severity = open->severity;
  step.message =
      st.head + (st.out ? std::string(" ") + side + " the limit " + number_text(t.limit) + st.sure
                        : ", not yet " + st.inside);
  return step;
}

}  // namespace staracc::alerts
