// SPDX-License-Identifier: Apache-2.0
// staracc analyze: the accuracy engine over CSV samples (docs/methods.md).

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "commands.hpp"
#include "options.hpp"
#include "staracc/analysis/interval.hpp"
#include "staracc/core/allocator.hpp"
#include "staracc/core/time.hpp"
#include "staracc/csv/samples_csv.hpp"
#include "staracc/jobs/orbit_jobs.hpp"
#include "staracc/mission/method_options.hpp"
#include "staracc/report/json.hpp"
#include "staracc/report/table.hpp"
#include "staracc/store/store.hpp"

namespace staracc::service {

namespace {

struct AnalyzeFlags {
  std::string csv_path, dual_path, db_path, from_text, to_text, mission_path;
  std::string unit_a, unit_b;
  std::vector<std::string> units;
  bool json_out = false;
};

// The flags; an exit code when the command is done (--help, a usage error).
std::optional<int> parse_analyze_flags(std::span<char* const> args, AnalyzeFlags& f) {
  OptionParser p(
      "staracc analyze (--db PATH | --csv FILE [--dual FILE]) [--mission FILE|NAME] [--unit NAME] "
      "[--from T] [--to T] [--json]",
      "Runs every accuracy method on the samples of an interval and prints a per-axis\n"
      "table (arcsec, 3 sigma), or JSON with --json. Times are unix seconds or ISO 8601\n"
      "UTC; the interval runs from --from inclusive to --to exclusive, and is the\n"
      "extent of the data where they are not given. The method options (sample\n"
      "periods, nominal angle, sky rate) come from the mission dictionary, as in the\n"
      "per-orbit jobs.");
  p.value("db", "PATH|URI",
          "the store that 'staracc ingest' filled: an SQLite file or a postgresql:// URI",
          &f.db_path);
  p.value("csv", "FILE",
          "attitude samples: unit,time,q0,q1,q2,q3,valid,mode[,detected,guide,attitude_stars,"
          "mount_temp_c,detector_temp_c,gray_dn] (an empty cell: no value), as the API's "
          "sample CSV has them",
          &f.csv_path);
  p.value("dual", "FILE",
          "OBC dual-unit samples: "
          "time,orbit,arg_lat_deg,time_a,qa0..qa3,valid_a,time_b,qb0..qb3,valid_b",
          &f.dual_path);
  p.values("unit", "NAME", "report only this unit (repeatable); the angle still uses every unit",
           &f.units);
  p.mission(&f.mission_path);
  p.value("unit-a", "NAME",
          "the unit whose quaternion is qa in the dual file (default: the mission's unit A)",
          &f.unit_a);
  p.value("unit-b", "NAME",
          "the unit whose quaternion is qb in the dual file (default: the mission's unit B)",
          &f.unit_b);
  p.value("from", "T", "start of the interval, inclusive", &f.from_text);
  p.value("to", "T", "end of the interval, exclusive", &f.to_text);
  p.flag("json", "print the result as JSON (the shape of docs/methods.md)", &f.json_out);
  if (const auto done = p.parse_command_line(args, "staracc analyze")) return done;
  if (f.csv_path.empty() && f.dual_path.empty() && f.db_path.empty()) {
    std::fprintf(
        stderr, "staracc analyze: give --db PATH, or --csv FILE and/or --dual FILE (see --help)\n");
    return kExitUsage;
  }
  if (!f.db_path.empty() && !(f.csv_path.empty() && f.dual_path.empty())) {
    std::fprintf(stderr, "staracc analyze: --db and --csv/--dual are alternatives; give one\n");
    return kExitUsage;
  }
  return std::nullopt;
}

// --from and --to into the input; an error is a usage error.
Result<void> read_bounds(const AnalyzeFlags& f, analysis::IntervalInput& input) {
  for (auto [text, slot, name] : {std::tuple{&f.from_text, &input.from, "--from"},
                                  std::tuple{&f.to_text, &input.to, "--to"}}) {
    if (text->empty()) continue;
    const auto t = parse_time(*text);
    if (!t) return t.failure().in(std::string(name) + ": ");
    *slot = t.value();
  }
  if (input.from && input.to && *input.to <= *input.from)
    return make_error("--to must be after --from");
  return {};
}

// The interval's samples of the mission from the store.
Result<void> load_from_store(const std::string& db_path, const mission::MissionDictionary& mission,
                             analysis::IntervalInput& input) {
  if (!store::is_postgres_location(db_path) && !std::filesystem::exists(db_path))
    return make_error(db_path + ": no such database (fill one with 'staracc ingest')");
  auto store = store::Store::open(db_path, mission.mission, store::MissionUse::kExisting);
  if (!store) return store.failure();
  if (auto r = jobs::load_stored_interval(store.value(), mission, input.from, input.to, input); !r)
    return r.failure().in(db_path + ": ");
  return {};
}

// The samples from the CSV files given.
Result<void> load_from_csv(const AnalyzeFlags& f, analysis::IntervalInput& input) {
  if (!f.csv_path.empty()) {
    auto samples = csv::read_samples_file(f.csv_path);
    if (!samples) return samples.failure();
    input.units = std::move(samples).value();
  }
  if (!f.dual_path.empty()) {
    auto dual = csv::read_dual_file(f.dual_path);
    if (!dual) return dual.failure();
    input.dual = std::move(dual).value();
  }
  return {};
}

// Every --unit is one of the input's.
Result<void> check_units(const AnalyzeFlags& f, const analysis::IntervalInput& input) {
  for (const std::string& u : f.units) {
    const bool known = std::any_of(input.units.begin(), input.units.end(),
                                   [&](const analysis::UnitInput& x) { return x.name == u; });
    if (!known) {
      return make_error("--unit " + u + ": no such unit in " +
                        (f.db_path.empty() ? f.csv_path : f.db_path));
    }
  }
  return {};
}

}  // namespace

int analyze_command(std::span<char* const> args) {
  AnalyzeFlags f;
  if (const auto done = parse_analyze_flags(args, f)) return *done;
  auto fail = [](int code, const std::string& why) {
    std::fprintf(stderr, "staracc analyze: %s\n", why.c_str());
    return code;
  };
  const auto mission = mission::load_mission_or_default(f.mission_path);
  if (!mission) return fail(kExitFailure, mission.error());
  prefer_huge_pages_for_heap(std::size_t{48} << 20);  // an interval is read once, then ends
  analysis::IntervalInput input;
  if (auto r = read_bounds(f, input); !r) return fail(kExitUsage, r.error());
  auto loaded = f.db_path.empty() ? load_from_csv(f, input)
                                  : load_from_store(f.db_path, mission.value(), input);
  if (!loaded) return fail(kExitFailure, loaded.error());
  // The dual file's pair as the flags name it, else as the mission does.
  input.unit_a = f.unit_a.empty() ? mission.value().unit_a() : f.unit_a;
  input.unit_b = f.unit_b.empty() ? mission.value().unit_b() : f.unit_b;
  if (auto r = check_units(f, input); !r) return fail(kExitFailure, r.error());

  // One interval, nothing else to run: its units on as many cores as there are.
  const analysis::IntervalResult result =
      analysis::analyze_interval(input, mission::method_options(mission.value()),
                                 std::max(1U, std::thread::hardware_concurrency()));
  if (f.json_out) {
    std::cout << report::interval_json(result, f.units)
                     .dump(2, ' ', false, nlohmann::json::error_handler_t::replace)
              << '\n';
  } else {
    std::cout << report::interval_table(result, f.units);
  }
  return kExitOk;
}

}  // namespace staracc::service
