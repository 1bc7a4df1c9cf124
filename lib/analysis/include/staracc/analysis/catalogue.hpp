// SPDX-License-Identifier: Apache-2.0
#pragma once
// The accuracy figures of an interval's result, each declared once: its name, what it
// is of, its axes and unit, where it sits in the result's JSON, its Prometheus sample,
// its key in an orbit list, and the alert rule that holds it with the source of that
// rule's default limit. The JSON writer (report), the orbit list, its CSV and the
// trends (api), /metrics, the alert rules and their observations (alerts),
// `staracc process`'s and `staracc analyze`'s tables and the console's figure list
// (GET /api/v1/figures) are all made from this list: adding a figure is one entry in
// catalogue.cpp.

#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "staracc/analysis/interval.hpp"
#include "staracc/analysis/uncertainty.hpp"

namespace staracc::analysis {

// What a figure is of.
enum class FigureScope {
  kUnit,        // each unit's own series (METHODS §2, §3)
  kPair,        // the pair's, once (METHODS §4, §7)
  kUnitOfPair,  // each unit of the pair, from the pair's relative attitude (METHODS §7)
};

// Where the default limit of a figure's alert rule comes from: the mission
// dictionary's constants, which the alerts module reads.
enum class FigureLimit {
  kNone,   // the figure has no rule
  kNea,    // the ICD's NEA specification per axis
  kLsfe,   // the ICD's LSFE specification per axis
  kTotal,  // per axis, the root sum of squares of the NEA and LSFE specifications
  kAngle,  // the dictionary's inter-boresight 3σ limit
};

struct Figure {
  std::string_view name;         // the API's figure=, and its rule's name where one holds it
  std::string_view title;        // a table heading: "NEA 3σ"
  std::string_view description;  // one line with its METHODS section (its rule's, too)
  FigureScope scope = FigureScope::kUnit;
  bool per_axis = true;            // one value per sensor axis x, y, z; else one value
  std::string_view unit;           // of measure
  std::string_view json_pointer;   // in report::interval_json, with {unit} and {axis} in it
  std::string_view metric_family;  // its /metrics gauge; "" when not exported
  std::string_view metric_label;   // that gauge's figure= label
  std::string_view list_key;       // its key in an orbit list's headline and CSV; "" none
  std::string_view rule;           // the alert rule that holds it; "" none
  FigureLimit limit = FigureLimit::kNone;
  bool rule_enabled = false;  // the rule is on by default
  // The figure of `result` for `unit` (a per-unit figure's; ignored for the pair's) and
  // `axis` (one of figure_axes). Unset where the method made none (too little data, no
  // pair): a figure is never a silent 0.
  std::optional<double> (*value)(const IntervalResult& result, std::string_view unit,
                                 std::string_view axis) = nullptr;
  // Whether the method made it for `unit`, and if not, why (for a person): `value` is
  // set exactly where this is ok, except on an axis the method could make no figure
  // for (full_band where the split's model gives a negative variance: the result's
  // per_unit_unfit names it; lsfe_corrected where it is only an upper bound, which its
  // interval gives, and its upper_bound_only names).
  Outcome (*made)(const IntervalResult& result, std::string_view unit) = nullptr;
  // The samples (or grid points) it was computed from: a count, not an effective
  // number of independent samples.
  std::size_t (*samples)(const IntervalResult& result, std::string_view unit) = nullptr;
  // Where its 95 % interval ({lower, upper, effective_samples}, uncertainty.hpp) sits
  // in the JSON, like json_pointer; "" for a figure without one yet.
  std::string_view interval_pointer;
  // Its 95 % interval where `value` is set and the figure has one (and where an upper
  // bound is all there is: lsfe_corrected); else unset.
  std::optional<Bounds> (*bounds)(const IntervalResult& result, std::string_view unit,
                                  std::string_view axis) = nullptr;
};

// Every figure, in the order the orbit list, the CSV, /metrics and the alert
// observations give them.
std::span<const Figure> figures();

// The figure named `name`, or null.
const Figure* find_figure(std::string_view name);

// The axes a figure is given on, as `value` and figure_pointer take them: "x", "y", "z",
// or the one "" of a figure without axes.
std::span<const std::string_view> figure_axes(const Figure& figure);

// Its name as the API writes it: "unit", "pair", "unit_of_pair".
std::string_view scope_name(FigureScope scope);

// The figure's JSON pointer with the unit and axis put in (the unit escaped as
// RFC 6901 wants, so a name holding '/' or '~' stays one key).
std::string figure_pointer(const Figure& figure, std::string_view unit, std::string_view axis);
// The same of its interval_pointer ("" where it has none).
std::string interval_pointer(const Figure& figure, std::string_view unit, std::string_view axis);

// The member of a result the figure is in ("units", "angle", "relative"): a result
// without it was made without that method.
std::string figure_section(const Figure& figure);

}  // namespace staracc::analysis
