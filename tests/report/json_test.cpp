// SPDX-License-Identifier: Apache-2.0
#include "staracc/report/json.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include <nlohmann/json.hpp>
#include <set>
#include <string_view>

#include "staracc/report/table.hpp"
#include "staracc/sim/scenario.hpp"

namespace staracc::report {
namespace {

analysis::IntervalResult one_orbit() {
  const sim::SimulatedData d = sim::simulate(sim::pujiang1_scenario(1.0, 5));
  analysis::IntervalInput in;
  in.units = d.units;
  in.dual = d.dual;
  return analysis::analyze_interval(in);
}

TEST(IntervalJson, HasTheDocumentedShape) {
  const nlohmann::json j = interval_json(one_orbit());
  ASSERT_TRUE(j.contains("interval"));
  EXPECT_EQ(j["interval"]["from"].get<std::string>().size(), 24u);  // ISO with ms and Z
  for (const char* unit : {"APS", "CCD"}) {
    const auto& u = j["units"][unit];
    for (const char* key : {"samples", "used", "segments", "nea", "nea_white", "total", "lsfe",
                            "sky_rate_deg_s", "stars"}) {
      EXPECT_TRUE(u.contains(key)) << unit << " lacks " << key;
    }
    for (const char* axis : {"x", "y", "z"}) {
      EXPECT_TRUE(u["nea"][axis].is_number()) << unit;
      EXPECT_TRUE(u["total"][axis].is_number()) << unit;
    }
    EXPECT_EQ(u["total"]["window"], 80);
    EXPECT_EQ(u["total"]["degree"], 7);
    EXPECT_FALSE(u["nea"].contains("reason"));
  }
  const auto& a = j["angle"];
  for (const char* key :
       {"samples", "mean_deg", "bias_arcsec", "angle_3sigma", "omega_deg_s", "e_rms", "e_max",
        "paper", "aligned", "orbit_amplitude_arcsec", "temperature_correlation"}) {
    EXPECT_TRUE(a.contains(key)) << "angle lacks " << key;
  }
  EXPECT_TRUE(a["paper"]["combined"].is_number());
  EXPECT_TRUE(a["aligned"]["angle_3sigma"].is_number());
  EXPECT_TRUE(a["temperature_correlation"]["CCD"]["r"].is_number());
  EXPECT_EQ(j["parameters"]["total"]["window"], 80);
}

TEST(IntervalJson, MissingInputsAreNullWithAReason) {
  analysis::IntervalInput in;
  in.units.push_back({"APS", {}, {}});
  in.from = 0;
  in.to = 100;
  const nlohmann::json j = interval_json(analysis::analyze_interval(in));
  const auto& u = j["units"]["APS"];
  EXPECT_TRUE(u["nea"]["x"].is_null());
  EXPECT_NE(u["nea"]["reason"].get<std::string>().find("insufficient data"), std::string::npos);
  EXPECT_TRUE(u["total"]["z"].is_null());
  EXPECT_TRUE(u["lsfe"]["y"].is_null());
  EXPECT_TRUE(u["sky_rate_deg_s"].is_null());
  EXPECT_TRUE(j["angle"]["angle_3sigma"].is_null());
  EXPECT_TRUE(j["angle"]["aligned"]["angle_3sigma"].is_null());
  EXPECT_TRUE(j["angle"].contains("reason"));
}

TEST(IntervalJson, CanBeLimitedToNamedUnits) {
  const nlohmann::json j = interval_json(one_orbit(), {"CCD"});
  EXPECT_FALSE(j["units"].contains("APS"));
  EXPECT_TRUE(j["units"].contains("CCD"));
}

// The catalogue and the JSON agree: each figure is at its pointer, equal to the typed
// result's, on a full orbit (every figure made) and on an empty one (none made, each
// null or absent, never 0).
TEST(FigureCatalogue, EveryFigureIsAtItsPlaceInTheResultsJson) {
  analysis::IntervalInput empty;
  empty.units.push_back({"APS", {}, {}});
  empty.from = 0;
  empty.to = 100;
  for (const bool full : {true, false}) {
    const analysis::IntervalResult r = full ? one_orbit() : analysis::analyze_interval(empty);
    const nlohmann::json j = interval_json(r);
    for (const analysis::Figure& f : analysis::figures()) {
      const std::vector<std::string> units = f.scope == analysis::FigureScope::kPair
                                                 ? std::vector<std::string>{""}
                                                 : std::vector<std::string>{"APS", "CCD"};
      for (const std::string& unit : units) {
        for (const std::string_view axis : analysis::figure_axes(f)) {
          const std::string a(axis);
          const std::optional<double> typed = f.value(r, unit, axis);
          EXPECT_EQ(figure_at(j, f, unit, a), typed) << f.name << " " << unit << " " << a;
          if (f.name != "full_band") {
            EXPECT_EQ(typed.has_value(), full) << f.name << " " << unit << " " << a;
          }
          // Where a figure is missing, its result says why.
          const analysis::Outcome made = f.made(r, unit);
          // The one exception: the split may have no figure on an axis its model does
          // not fit, where it is made for the unit.
          if (f.name == "full_band") {
            EXPECT_TRUE(made.ok || !typed.has_value()) << unit;
          } else {
            EXPECT_EQ(made.ok, typed.has_value()) << f.name << " " << unit;
          }
          EXPECT_EQ(made.reason.empty(), made.ok) << f.name << " " << unit;
          // Its interval, where it has one, is around it and at its place.
          if (f.interval_pointer.empty()) continue;
          const std::optional<analysis::Bounds> b = f.bounds(r, unit, axis);
          EXPECT_EQ(b.has_value(), typed.has_value()) << f.name << " " << unit << " " << a;
          const nlohmann::json::json_pointer at(analysis::interval_pointer(f, unit, axis));
          if (!b) {
            EXPECT_TRUE(!j.contains(at) || j.at(at).is_null()) << f.name;
            continue;
          }
          EXPECT_LE(b->lower, *typed) << f.name << " " << unit << " " << a;
          EXPECT_GE(b->upper, *typed) << f.name << " " << unit << " " << a;
          EXPECT_GT(b->effective_samples, 0) << f.name;
          ASSERT_TRUE(j.contains(at)) << at.to_string();
          EXPECT_EQ(j.at(at)["lower"], b->lower) << f.name;
          EXPECT_EQ(j.at(at)["upper"], b->upper) << f.name;
        }
        EXPECT_EQ(f.samples(r, unit) > 0, full) << f.name << " " << unit;
      }
    }
  }
}

TEST(FigureCatalogue, EachFigureIsDeclaredOnceAndItsPlaceFitsItsShape) {
  std::set<std::string_view> names, list_keys, rules;
  for (const analysis::Figure& f : analysis::figures()) {
    EXPECT_TRUE(names.insert(f.name).second) << f.name;
    if (!f.list_key.empty()) {
      EXPECT_TRUE(list_keys.insert(f.list_key).second) << f.name;
    }
    if (!f.rule.empty()) {
      EXPECT_TRUE(rules.insert(f.rule).second) << f.name;
    }
    EXPECT_EQ(f.rule.empty(), f.limit == analysis::FigureLimit::kNone) << f.name;
    EXPECT_EQ(f.json_pointer.find("{unit}") != std::string_view::npos,
              f.scope != analysis::FigureScope::kPair)
        << f.name;
    EXPECT_EQ(f.json_pointer.find("{axis}") != std::string_view::npos, f.per_axis) << f.name;
    EXPECT_EQ(f.metric_family.empty(), f.metric_label.empty()) << f.name;
    EXPECT_FALSE(f.title.empty() || f.description.empty() || f.unit.empty()) << f.name;
    EXPECT_NE(f.value, nullptr) << f.name;
    EXPECT_NE(f.made, nullptr) << f.name;
    EXPECT_NE(f.samples, nullptr) << f.name;
    EXPECT_EQ(analysis::find_figure(f.name), &f);
  }
  EXPECT_EQ(analysis::find_figure("sharpness"), nullptr);
  // A unit's name is one key of the pointer, whatever it holds.
  EXPECT_EQ(analysis::figure_pointer(*analysis::find_figure("nea"), "a/b~c", "y"),
            "/units/a~1b~0c/nea/y");
  EXPECT_EQ(analysis::figure_section(*analysis::find_figure("angle_aligned")), "angle");
}

// #30: the split's model gives a negative variance on a cross-boresight axis of each
// unit of the default orbit (their x and y errors correlate); there it is null and
// named, never a 0.
TEST(IntervalJson, TheSplitsAxesItsModelDoesNotFitAreNullAndNamed) {
  const analysis::IntervalResult r = one_orbit();
  const nlohmann::json j = interval_json(r);
  const nlohmann::json& per_unit = j["relative"]["per_unit"];
  std::vector<std::string> nulls;
  for (const char* unit : {"APS", "CCD"}) {
    for (const char* axis : {"x", "y", "z"}) {
      if (per_unit[unit][axis].is_null()) {
        nulls.push_back(std::string(unit) + " " + axis);
      } else {
        EXPECT_GT(per_unit[unit][axis].get<double>(), 0) << unit << axis;
      }
    }
  }
  ASSERT_FALSE(nulls.empty()) << per_unit.dump();
  EXPECT_EQ(j["relative"]["per_unit_unfit"], nlohmann::json(nulls));
  EXPECT_NE(j["relative"]["per_unit_unfit_reason"].get<std::string>().find("negative variance"),
            std::string::npos);
}

// The table's figure rows are the catalogue's: each figure once per unit it is of,
// with its value to two decimals.
TEST(IntervalTable, ShowsEveryFigureOfTheCatalogueForEachUnitAndThePair) {
  const analysis::IntervalResult r = one_orbit();
  const std::string t = interval_table(r);
  EXPECT_NE(t.find("Unit APS"), std::string::npos);
  EXPECT_NE(t.find("Unit CCD"), std::string::npos);
  EXPECT_NE(t.find("Pair APS-CCD"), std::string::npos);
  EXPECT_NE(t.find("Inter-boresight angle APS-CCD"), std::string::npos);
  auto occurrences = [&t](const std::string& s) {
    std::size_t n = 0;
    for (std::size_t at = t.find(s); at != std::string::npos; at = t.find(s, at + 1)) ++n;
    return n;
  };
  for (const analysis::Figure& f : analysis::figures()) {
    const std::string title = std::string("  ") + std::string(f.title) + " ";
    switch (f.scope) {
      case analysis::FigureScope::kUnit:
        EXPECT_EQ(occurrences(title), 2U) << f.name;
        break;
      case analysis::FigureScope::kPair:
        EXPECT_EQ(occurrences(title), 1U) << f.name;
        break;
      case analysis::FigureScope::kUnitOfPair:
        EXPECT_EQ(occurrences(std::string("  ") + std::string(f.title) + ", APS "), 1U);
        EXPECT_EQ(occurrences(std::string("  ") + std::string(f.title) + ", CCD "), 1U);
        break;
    }
    if (!f.interval_pointer.empty()) {
      const std::optional<analysis::Bounds> b =
          f.bounds(r, f.scope == analysis::FigureScope::kPair ? "" : "APS", f.per_axis ? "x" : "");
      char range[48];
      std::snprintf(range, sizeof range, " %.2f-%.2f ", b->lower, b->upper);
      EXPECT_NE(t.find(range), std::string::npos) << f.name << range;
    }
    char value[32];
    std::snprintf(
        value, sizeof value, " %.2f ",
        f.value(r, f.scope == analysis::FigureScope::kPair ? "" : "APS", f.per_axis ? "x" : "")
            .value());
    EXPECT_NE(t.find(value), std::string::npos) << f.name << value;
  }
}

}  // namespace
}  // namespace staracc::report

namespace staracc::report {
namespace {

// analyze_interval's unit threads change when a figure is ready, never the figure: the
// whole result, as JSON, is the same on one thread, two and more threads than units.
TEST(IntervalJson, TheResultIsTheSameOnAnyNumberOfUnitThreads) {
  sim::SimulatedData d = sim::simulate(sim::pujiang1_scenario(0.5, 7));
  analysis::IntervalInput in;
  in.units = d.units;
  in.dual = d.dual;
  in.unit_a = "APS";
  in.unit_b = "CCD";
  const std::string one = interval_json(analysis::analyze_interval(in, {}, 1)).dump();
  EXPECT_EQ(interval_json(analysis::analyze_interval(in, {}, 2)).dump(), one);
  EXPECT_EQ(interval_json(analysis::analyze_interval(in, {}, 5)).dump(), one);
  EXPECT_NE(one.find("\"APS\""), std::string::npos);
}

}  // namespace
}  // namespace staracc::report
