// staracc simulate: a simulated PuJiang-1 data set with the truth it was made from.

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "options.hpp"
#include "staracc/core/time.hpp"
#include "staracc/csv/samples_csv.hpp"
#include "staracc/sim/archive.hpp"
#include "staracc/sim/scenario.hpp"

namespace staracc::service {
namespace {

nlohmann::json truth_json(const sim::Truth& t) {
  nlohmann::json units = nlohmann::json::object();
  for (const sim::UnitTruth& u : t.units) {
    auto axes = [](const analysis::Axes& a) {
      return nlohmann::json{{"x", a.x}, {"y", a.y}, {"z", a.z}};
    };
    units[u.name] = {
        {"noise_3sigma_arcsec", axes(u.noise_3sigma_arcsec)},
        {"noise_sigma_at_reference_stars_arcsec", axes(u.noise_sigma_at_reference_arcsec)},
        {"fov_error_amplitude_arcsec", axes(u.fov_error_amplitude_arcsec)},
        {"thermal_error_arcsec", u.thermal_error_arcsec},
        {"exposure_period_s", u.exposure_period_s}};
  }
  return {{"units", units},
          {"inter_boresight_deg", t.inter_boresight_deg},
          {"angle_error_3sigma_arcsec", t.angle_error_3sigma_arcsec},
          {"sky_rate_deg_s", t.sky_rate_deg_s}};
}

bool write_file(const std::filesystem::path& path, const auto& write) {  // NOLINT
  // Written beside the target and renamed into place, so that a reader never sees a
  // half-written file and an interrupted run leaves the old one.
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) return false;
    write(out);
    out.flush();
    if (!out) return false;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  return !ec;
}

}  // namespace

int simulate_command(std::span<char* const> args) {
  std::string csv_dir, out_path, truth_path, mission_path;
  std::string orbits_text = "1", seed_text = "1", start_text;
  bool faults = false, randomize = false;
  std::vector<std::string> noise;
  OptionParser p(
      "staracc simulate (--out FILE | --csv-dir DIR) [--truth FILE] [--orbits N] [--seed S] "
      "[--faults] [--randomize]",
      "Simulates PuJiang-1's two star trackers on an Earth-pointing orbit (ICD section 5):\n"
      "APS and CCD 25.91 deg apart, each exposing at its own period (330 and 247 ms),\n"
      "white noise scaled with the star count, field-of-view-period errors, an orbit-\n"
      "period thermal term and two invalid minutes of the CCD per orbit. Writes an\n"
      "archive of CADUs per the ICD (--out) for 'staracc ingest', or CSV files\n"
      "(--csv-dir) for 'staracc analyze --csv', and the truth as JSON.");
  p.value("out", "FILE", "write the archive here; the truth goes to FILE.truth.json", &out_path);
  p.value("csv-dir", "DIR", "write samples.csv, dual.csv and truth.json here (made if missing)",
          &csv_dir);
  p.value("truth", "FILE", "write the truth JSON here instead", &truth_path);
  p.value("mission", "FILE", "the mission dictionary of the archive (default " + mission_path + ")",
          &mission_path);
  p.flag("faults",
         "corrupted and lost frames, garbage between CADUs, a foreign frame, a cut-short last CADU",
         &faults);
  p.flag("randomize", "randomise the frames (CCSDS 131.0-B); ingest then needs --randomized",
         &randomize);
  p.value("orbits", "N", "how many 95 min orbits (default 1; fractions allowed)", &orbits_text);
  p.value("start", "T",
          "first sample time, unix seconds or ISO 8601 UTC (default 2027-01-01T00:00:00Z)",
          &start_text);
  p.value("seed", "S", "random seed (default 1); the same seed gives the same data", &seed_text);
  p.values("noise", "UNIT=FACTOR", "multiply a unit's white noise, e.g. CCD=2 (repeatable)",
           &noise);
  if (const auto done = p.parse_command_line(args, "staracc simulate")) return *done;
  if (csv_dir.empty() == out_path.empty()) {
    std::fprintf(stderr,
                 "staracc simulate: give one of --out FILE or --csv-dir DIR (see --help)\n");
    return kExitUsage;
  }
  double orbits = 0;
  std::uint64_t seed = 0;
  try {
    std::size_t used = 0;
    orbits = std::stod(orbits_text, &used);
    if (used != orbits_text.size() || !(orbits > 0) || orbits > 400)
      throw std::invalid_argument("");
  } catch (const std::exception&) {
    std::fprintf(stderr, "staracc simulate: --orbits %s: give a number above 0 and at most 400\n",
                 orbits_text.c_str());
    return kExitUsage;
  }
  try {
    std::size_t used = 0;
    seed = std::stoull(seed_text, &used);
    if (used != seed_text.size()) throw std::invalid_argument("");
  } catch (const std::exception&) {
    std::fprintf(stderr, "staracc simulate: --seed %s: give a whole number\n", seed_text.c_str());
    return kExitUsage;
  }

  sim::Scenario scenario = sim::pujiang1_scenario(orbits, seed);
  if (!start_text.empty()) {
    const auto t = parse_time(start_text);
    if (!t) {
      std::fprintf(stderr, "staracc simulate: --start: %s\n", t.error().c_str());
      return kExitUsage;
    }
    scenario.start_time = t.value();
  }
  for (const std::string& n : noise) {
    const auto eq = n.find('=');
    sim::TrackerSpec* unit = nullptr;
    for (sim::TrackerSpec& t : scenario.trackers) {
      if (eq != std::string::npos && t.name == n.substr(0, eq)) unit = &t;
    }
    char* end = nullptr;
    const double factor = eq == std::string::npos ? 0 : std::strtod(n.c_str() + eq + 1, &end);
    if (!unit || end == n.c_str() + eq + 1 || *end != '\0' || !(factor > 0) || factor > 100) {
      std::fprintf(
          stderr,
          "staracc simulate: --noise %s: give UNIT=FACTOR with a unit of the scenario (APS, CCD) "
          "and a factor above 0 and at most 100\n",
          n.c_str());
      return kExitUsage;
    }
    unit->noise_arcsec = {unit->noise_arcsec.x * factor, unit->noise_arcsec.y * factor,
                          unit->noise_arcsec.z * factor};
  }
  const sim::SimulatedData data = sim::simulate(scenario);
  nlohmann::json truth = truth_json(data.truth);
  const std::string where = out_path.empty() ? csv_dir : out_path;
  bool ok = true;
  if (!out_path.empty()) {
    auto mission = mission::load_mission_or_default(mission_path);
    if (!mission) {
      std::fprintf(stderr, "staracc simulate: %s\n", mission.error().c_str());
      return kExitFailure;
    }
    mission::MissionDictionary m = std::move(mission).value();
    if (randomize) m.randomized = true;
    if (auto r = sim::check_archive_mission(data, m); !r) {
      std::fprintf(stderr, "staracc simulate: mission %s: %s\n", m.mission.c_str(),
                   r.error().c_str());
      return kExitFailure;
    }
    const auto parent = std::filesystem::path(out_path).parent_path();
    std::error_code ec;
    if (!parent.empty()) std::filesystem::create_directories(parent, ec);
    if (ec) {
      std::fprintf(stderr, "staracc simulate: cannot make %s: %s\n", parent.c_str(),
                   ec.message().c_str());
      return kExitFailure;
    }
    sim::ArchiveStats stats;
    ok = write_file(out_path, [&](std::ostream& o) {
      stats = sim::write_archive(data, m, {faults, seed}, [&](std::span<const std::uint8_t> b) {
        o.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
      });
    });
    truth["archive"] = {{"cadus", stats.cadus},
                        {"bytes", stats.bytes},
                        {"randomized", m.randomized},
                        {"corrupted", stats.corrupted},
                        {"corrupted_aocs", stats.corrupted_aocs},
                        {"dropped", stats.dropped},
                        {"dropped_aocs", stats.dropped_aocs},
                        {"garbage_insertions", stats.garbage_insertions},
                        {"foreign_frames", stats.foreign_frames},
                        {"idle_frames", stats.idle_frames},
                        {"truncated_last", stats.truncated_last},
                        {"packets",
                         {{"attitude", stats.attitude_packets},
                          {"aux", stats.aux_packets},
                          {"orbit_angles", stats.orbit_angle_packets},
                          {"dual", stats.dual_packets},
                          {"other", stats.other_packets}}}};
    if (truth_path.empty()) truth_path = out_path + ".truth.json";
  } else {
    std::error_code ec;
    std::filesystem::create_directories(csv_dir, ec);
    if (ec) {
      std::fprintf(stderr, "staracc simulate: cannot make %s: %s\n", csv_dir.c_str(),
                   ec.message().c_str());
      return kExitFailure;
    }
    const std::filesystem::path dir(csv_dir);
    if (truth_path.empty()) truth_path = (dir / "truth.json").string();
    ok = write_file(dir / "samples.csv",
                    [&](std::ostream& o) { csv::write_samples(o, data.units); }) &&
         write_file(dir / "dual.csv", [&](std::ostream& o) { csv::write_dual(o, data.dual); });
  }
  ok = ok && write_file(truth_path, [&](std::ostream& o) {
         o << truth.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
       });
  if (!ok) {
    std::fprintf(stderr, "staracc simulate: cannot write %s\n", where.c_str());
    return kExitFailure;
  }
  std::size_t samples = 0;
  for (const auto& u : data.units) samples += u.attitude.size();
  std::fprintf(stderr,
               "staracc simulate: %.2f orbit(s), %zu attitude samples, %zu dual samples -> %s\n",
               orbits, samples, data.dual.size(), where.c_str());
  return kExitOk;
}

}  // namespace staracc::service
