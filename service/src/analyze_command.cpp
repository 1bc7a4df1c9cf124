// staracc analyze: the accuracy engine over CSV samples (docs/methods.md).

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "options.hpp"
#include "staracc/analysis/interval.hpp"
#include "staracc/core/time.hpp"
#include "staracc/csv/samples_csv.hpp"
#include "staracc/mission/method_options.hpp"
#include "staracc/report/json.hpp"
#include "staracc/report/table.hpp"
#include "staracc/store/store.hpp"

namespace staracc::service {

int analyze_command(std::span<char* const> args) {
  std::string csv_path, dual_path, db_path, from_text, to_text, mission_path;
  std::string unit_a, unit_b;
  std::vector<std::string> units;
  bool json_out = false;
  OptionParser p(
      "staracc analyze (--db PATH | --csv FILE [--dual FILE]) [--mission FILE] [--unit NAME] "
      "[--from T] [--to T] [--json]",
      "Runs every accuracy method on the samples of an interval and prints a per-axis\n"
      "table (arcsec, 3 sigma), or JSON with --json. Times are unix seconds or ISO 8601\n"
      "UTC; the interval runs from --from inclusive to --to exclusive, and is the\n"
      "extent of the data where they are not given. The method options (sample\n"
      "periods, nominal angle, sky rate) come from the mission dictionary, as in the\n"
      "per-orbit jobs.");
  p.value("db", "PATH", "the SQLite store that 'staracc ingest' filled", &db_path);
  p.value("csv", "FILE",
          "attitude samples: "
          "unit,time,q0,q1,q2,q3,valid,mode[,detected,guide,attitude_stars,mount_temp_c]",
          &csv_path);
  p.value("dual", "FILE",
          "OBC dual-unit samples: "
          "time,orbit,arg_lat_deg,time_a,qa0..qa3,valid_a,time_b,qb0..qb3,valid_b",
          &dual_path);
  p.values("unit", "NAME", "report only this unit (repeatable); the angle still uses every unit",
           &units);
  p.value("mission", "FILE",
          "the mission dictionary (default $STARACC_MISSION, else the built-in PuJiang-1)",
          &mission_path);
  p.value("unit-a", "NAME",
          "the unit whose quaternion is qa in the dual file (default: the mission's unit A)",
          &unit_a);
  p.value("unit-b", "NAME",
          "the unit whose quaternion is qb in the dual file (default: the mission's unit B)",
          &unit_b);
  p.value("from", "T", "start of the interval, inclusive", &from_text);
  p.value("to", "T", "end of the interval, exclusive", &to_text);
  p.flag("json", "print the result as JSON (the shape of docs/methods.md)", &json_out);
  if (const auto done = p.parse_command_line(args, "staracc analyze")) return *done;
  if (csv_path.empty() && dual_path.empty() && db_path.empty()) {
    std::fprintf(
        stderr, "staracc analyze: give --db PATH, or --csv FILE and/or --dual FILE (see --help)\n");
    return kExitUsage;
  }
  if (!db_path.empty() && !(csv_path.empty() && dual_path.empty())) {
    std::fprintf(stderr, "staracc analyze: --db and --csv/--dual are alternatives; give one\n");
    return kExitUsage;
  }

  const auto mission = mission::load_mission_or_default(mission_path);
  if (!mission) {
    std::fprintf(stderr, "staracc analyze: %s\n", mission.error().c_str());
    return kExitFailure;
  }
  analysis::IntervalInput input;
  input.unit_a = unit_a.empty() ? mission.value().unit_a() : unit_a;
  input.unit_b = unit_b.empty() ? mission.value().unit_b() : unit_b;
  for (auto [text, slot, name] :
       {std::tuple{&from_text, &input.from, "--from"}, std::tuple{&to_text, &input.to, "--to"}}) {
    if (text->empty()) continue;
    const auto t = parse_time(*text);
    if (!t) {
      std::fprintf(stderr, "staracc analyze: %s: %s\n", name, t.error().c_str());
      return kExitUsage;
    }
    *slot = t.value();
  }
  if (input.from && input.to && *input.to <= *input.from) {
    std::fprintf(stderr, "staracc analyze: --to must be after --from\n");
    return kExitUsage;
  }
  if (!db_path.empty()) {
    if (!std::filesystem::exists(db_path)) {
      std::fprintf(stderr,
                   "staracc analyze: %s: no such database (fill one with 'staracc ingest')\n",
                   db_path.c_str());
      return kExitFailure;
    }
    auto store = store::Store::open(db_path);
    if (!store) {
      std::fprintf(stderr, "staracc analyze: %s\n", store.error().c_str());
      return kExitFailure;
    }
    auto loaded = store.value().samples().load_interval(input.from, input.to);
    if (!loaded) {
      std::fprintf(stderr, "staracc analyze: %s: %s\n", db_path.c_str(), loaded.error().c_str());
      return kExitFailure;
    }
    input.units = std::move(loaded.value().units);
    input.dual = std::move(loaded.value().dual);
  }
  if (!csv_path.empty()) {
    auto samples = csv::read_samples_file(csv_path);
    if (!samples) {
      std::fprintf(stderr, "staracc analyze: %s\n", samples.error().c_str());
      return kExitFailure;
    }
    input.units = std::move(samples).value();
  }
  if (!dual_path.empty()) {
    auto dual = csv::read_dual_file(dual_path);
    if (!dual) {
      std::fprintf(stderr, "staracc analyze: %s\n", dual.error().c_str());
      return kExitFailure;
    }
    input.dual = std::move(dual).value();
  }
  for (const std::string& u : units) {
    const bool known = std::any_of(input.units.begin(), input.units.end(),
                                   [&](const analysis::UnitInput& x) { return x.name == u; });
    if (!known) {
      std::fprintf(stderr, "staracc analyze: --unit %s: no such unit in %s\n", u.c_str(),
                   db_path.empty() ? csv_path.c_str() : db_path.c_str());
      return kExitFailure;
    }
  }

  const analysis::IntervalResult result =
      analysis::analyze_interval(input, mission::method_options(mission.value()));
  if (json_out) {
    std::cout << report::interval_json(result, units)
                     .dump(2, ' ', false, nlohmann::json::error_handler_t::replace)
              << '\n';
  } else {
    std::cout << report::interval_table(result, units);
  }
  return kExitOk;
}

}  // namespace staracc::service
