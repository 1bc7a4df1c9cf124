// SPDX-License-Identifier: Apache-2.0
// staracc simulate: a simulated PuJiang-1 data set with the truth it was made from.

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>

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
        {"error_3sigma_arcsec", axes(u.error_3sigma_arcsec)},
        {"noise_sigma_at_reference_stars_arcsec", axes(u.noise_sigma_at_reference_arcsec)},
        {"fov_error_amplitude_arcsec", axes(u.fov_error_amplitude_arcsec)},
        {"slow_error_amplitude_arcsec", axes(u.slow_error_amplitude_arcsec)},
        {"slow_error_period_s", u.slow_error_period_s},
        {"thermal_error_arcsec", u.thermal_error_arcsec},
        {"exposure_period_s", u.exposure_period_s}};
  }
  // Per orbit, each term's 3σ: what every per-orbit figure is validated against.
  nlohmann::json orbits = nlohmann::json::array();
  for (const sim::OrbitTruth& o : t.orbits) {
    auto axes = [](const analysis::Axes& a) {
      return nlohmann::json{{"x", a.x}, {"y", a.y}, {"z", a.z}};
    };
    nlohmann::json of_units = nlohmann::json::object();
    for (const sim::OrbitUnitTruth& u : o.units) {
      of_units[u.name] = {{"samples", u.samples},
                          {"white_3sigma", axes(u.white_3sigma)},
                          {"white_drawn_3sigma", axes(u.white_drawn_3sigma)},
                          {"fov_3sigma", axes(u.fov_3sigma)},
                          {"slow_3sigma", axes(u.slow_3sigma)},
                          {"thermal_3sigma", axes(u.thermal_3sigma)},
                          {"gauss_markov_3sigma", axes(u.gauss_markov_3sigma)},
                          {"total_3sigma", axes(u.total_3sigma)}};
    }
    orbits.push_back({{"orbit", o.orbit},
                      {"from", format_iso8601(o.from)},
                      {"to", format_iso8601(o.to)},
                      {"units", std::move(of_units)},
                      {"relative_3sigma", axes(o.relative_3sigma)},
                      {"angle_error_3sigma_arcsec", o.angle_error_3sigma_arcsec},
                      {"orbit_amplitude_arcsec", o.orbit_amplitude_arcsec}});
  }
  return {{"units", units},
          {"orbits", std::move(orbits)},
          {"inter_boresight_deg", t.inter_boresight_deg},
          {"angle_error_3sigma_arcsec", t.angle_error_3sigma_arcsec},
          {"sky_rate_deg_s", t.sky_rate_deg_s},
          {"pitch_rate_swing_percent", 100 * t.pitch_rate_swing}};
}

bool write_file(const std::filesystem::path& path, const auto& write) {  // NOLINT
  std::error_code status_ec;
  const auto status = std::filesystem::status(path, status_ec);
  if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
    // A device or a pipe (/dev/stdout, a FIFO): written in place, never replaced by a
    // file of ours; a write that fails there (/dev/full) is the command's failure.
    std::ofstream out(path);
    if (!out) return false;
    write(out);
    out.flush();
    return static_cast<bool>(out);
  }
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

nlohmann::json archive_json(const sim::ArchiveStats& stats, bool randomized) {
  return {{"cadus", stats.cadus},
          {"bytes", stats.bytes},
          {"randomized", randomized},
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
}

struct SimulateFlags {
  std::string csv_dir, out_path, truth_path, mission_path;
  std::string orbits_text = "1", seed_text = "1", start_text, rate_swing_text, vary_text;
  bool faults = false, randomize = false, packets = false, create_dirs = false;
  std::vector<std::string> noise, slow_error, thermal, fov_error, stars, gauss_markov;
};

// The flags that set the simulated errors' terms beyond noise and slow errors.
void declare_term_flags(OptionParser& p, SimulateFlags& f) {
  p.values("thermal", "UNIT=ARCSEC[@AXIS]",
           "the unit's orbit-period thermal term: its amplitude (0 to 3600; 0 turns it off) "
           "about sensor axis x, y or z, or about its default axis (the CCD's lies in the "
           "boresights' plane) (repeatable)",
           &f.thermal);
  p.values("fov-error", "UNIT=ARCSEC[@DEG]",
           "the unit's field-of-view error: sines of ARCSEC on x and y (its z/x noise ratio "
           "times it on z) of an angular period of DEG degrees of sky (0.1 to 20), in time "
           "that over the boresight's sky rate (repeatable)",
           &f.fov_error);
  p.values("stars", "UNIT=MEAN", "the unit's mean attitude star count (3 to 30; default 9 and 8)",
           &f.stars);
  p.values("gauss-markov", "UNIT=ARCSEC@S",
           "a stochastic slow error: a first-order Gauss-Markov process of standard deviation "
           "ARCSEC on x and y (its z/x noise ratio times it on z) and correlation time S "
           "seconds (10 to 86400) (repeatable)",
           &f.gauss_markov);
  p.value("vary-systematics", "SPREAD",
          "draw each seed's systematic errors: every sine's phase at random and its amplitude "
          "times a factor from 1 - SPREAD to 1 + SPREAD (0 to 1; default 0, the same for every "
          "seed)",
          &f.vary_text);
}

// The flags; an exit code when the command is done (--help, a usage error).
std::optional<int> parse_simulate_flags(std::span<char* const> args, SimulateFlags& f) {
  OptionParser p(
      "staracc simulate (--out FILE | --csv-dir DIR) [--create-dirs] [--truth FILE] [--orbits N] "
      "[--seed S] "
      "[--faults] [--randomize] [--packets] [--noise UNIT=FACTOR[@ORBIT]] [--slow-error "
      "UNIT=ARCSEC[@S]] "
      "[--rate-swing PERCENT] [--thermal UNIT=ARCSEC[@AXIS]] [--fov-error UNIT=ARCSEC[@DEG]] "
      "[--stars UNIT=MEAN] [--gauss-markov UNIT=ARCSEC@S] [--vary-systematics SPREAD]",
      "Simulates PuJiang-1's two star trackers on an Earth-pointing orbit (ICD section 5):\n"
      "APS and CCD 25.91 deg apart, each exposing at its own period (330 and 247 ms),\n"
      "white noise scaled with the star count, field-of-view-period errors, an orbit-\n"
      "period thermal term and two invalid minutes of the CCD per orbit. Writes an\n"
      "archive of CADUs per the ICD (--out) for 'staracc ingest', or with --packets a\n"
      "level-0 file of the same packets back to back, or CSV files (--csv-dir) for\n"
      "'staracc analyze --csv', and the truth as JSON, per orbit and term too (the 3 sigma\n"
      "of each unit's white noise, field-of-view, slow, thermal and Gauss-Markov errors,\n"
      "of the relative attitude, and the orbit term's amplitude). --slow-error and\n"
      "--rate-swing add what the paper's methods cannot see (METHODS section 2 step 8 and\n"
      "section 7); --vary-systematics gives each seed systematic errors of its own.");
  p.value("out", "FILE", "write the archive here; the truth goes to FILE.truth.json", &f.out_path);
  p.value("csv-dir", "DIR", "write samples.csv, dual.csv and truth.json here", &f.csv_dir);
  p.flag("create-dirs", "make the directory of --out or --csv-dir if it does not exist",
         &f.create_dirs);
  p.value("truth", "FILE", "write the truth JSON here instead", &f.truth_path);
  p.mission(&f.mission_path, "the mission dictionary of the archive");
  p.flag("faults",
         "corrupted and lost frames, garbage between CADUs, a foreign frame, a cut-short last CADU",
         &f.faults);
  p.flag("randomize", "randomise the frames (CCSDS 131.0-B); ingest then needs --randomized",
         &f.randomize);
  p.flag("packets", "write a level-0 file (packets back to back, no frames) instead of CADUs",
         &f.packets);
  p.value("orbits", "N", "how many 95 min orbits (default 1; fractions allowed)", &f.orbits_text);
  p.value("start", "T",
          "first sample time, unix seconds or ISO 8601 UTC (default 2026-01-01T00:00:00Z)",
          &f.start_text);
  p.value("seed", "S", "random seed (default 1); the same seed gives the same data", &f.seed_text);
  p.values("noise", "UNIT=FACTOR",
           "multiply a unit's white noise, e.g. CCD=2, or from orbit N on with CCD=2@N "
           "(repeatable)",
           &f.noise);
  p.values("slow-error", "UNIT=ARCSEC[@S]",
           "add errors slower than the sliding window: sines of ARCSEC on the unit's x and y "
           "axes (its z/x noise ratio times it on z), of period S seconds (15 to 86400, "
           "default 600) on x, S/1.37 on y and S/0.71 on z (repeatable)",
           &f.slow_error);
  declare_term_flags(p, f);
  p.value("rate-swing", "PERCENT",
          "the platform's pitch rate varies over the orbit by this percentage of the orbit "
          "rate (NOAA-20's is 0.6; 0 to 5, default 0)",
          &f.rate_swing_text);
  if (const auto done = p.parse_command_line(args, "staracc simulate")) return done;
  if (f.csv_dir.empty() == f.out_path.empty()) {
    std::fprintf(stderr,
                 "staracc simulate: give one of --out FILE or --csv-dir DIR (see --help)\n");
    return kExitUsage;
  }
  if (f.packets && (f.faults || f.randomize)) {
    std::fprintf(stderr,
                 "staracc simulate: --faults and --randomize are faults of frames; a level-0 "
                 "file (--packets) has none\n");
    return kExitUsage;
  }
  return std::nullopt;
}

// The whole of `text` as a number.
bool read_number(const std::string& text, double& out) {
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return !text.empty() && ec == std::errc{} && end == text.data() + text.size();
}

// UNIT=VALUE[@AT], the form of --noise and --slow-error: the scenario's unit, its
// value and AT where given; nothing where the text has another form.
struct UnitValue {
  sim::TrackerSpec* unit = nullptr;
  double value = 0;
  std::optional<double> at;
};

std::optional<UnitValue> unit_value(const std::string& text, sim::Scenario& scenario) {
  const auto eq = text.find('=');
  if (eq == std::string::npos) return std::nullopt;
  const auto at = text.find('@', eq);
  UnitValue v;
  for (sim::TrackerSpec& t : scenario.trackers) {
    if (t.name == text.substr(0, eq)) v.unit = &t;
  }
  const std::string value = text.substr(eq + 1, at == std::string::npos ? at : at - eq - 1);
  if (v.unit == nullptr || !read_number(value, v.value)) return std::nullopt;
  if (at != std::string::npos) {
    double a = 0;
    if (!read_number(text.substr(at + 1), a)) return std::nullopt;
    v.at = a;
  }
  return v;
}

// --noise UNIT=FACTOR[@ORBIT]: the unit's white noise times the factor, from orbit
// ORBIT on (the scenario's numbering) or throughout.
Result<void> apply_noise(const std::string& n, sim::Scenario& scenario) {
  const std::optional<UnitValue> v = unit_value(n, scenario);
  const bool ok = v && v->value > 0 && v->value <= 100 &&
                  (!v->at || (*v->at >= 1 && *v->at <= 1e9 && *v->at == std::floor(*v->at)));
  if (!ok) {
    return make_error("--noise " + n +
                      ": give UNIT=FACTOR or UNIT=FACTOR@ORBIT with a unit of the scenario "
                      "(APS, CCD), a factor above 0 and at most 100 and a whole orbit number");
  }
  sim::TrackerSpec& unit = *v->unit;
  const double factor = v->value;
  if (!v->at) {
    unit.noise_arcsec = {unit.noise_arcsec.x * factor, unit.noise_arcsec.y * factor,
                         unit.noise_arcsec.z * factor};
    return {};
  }
  unit.noise_step_orbit = static_cast<std::uint32_t>(*v->at);
  unit.noise_step_factor = factor;
  return {};
}

// --slow-error UNIT=ARCSEC[@S]: sines slower than the sliding window (METHODS §7).
Result<void> apply_slow_error(const std::string& e, sim::Scenario& scenario) {
  const std::optional<UnitValue> v = unit_value(e, scenario);
  const double arcsec = v ? v->value : 0, period_s = v ? v->at.value_or(600) : 0;
  const bool ok = v && arcsec > 0 && arcsec <= 3600 && period_s >= 15 && period_s <= 86400;
  if (!ok) {
    return make_error("--slow-error " + e +
                      ": give UNIT=ARCSEC or UNIT=ARCSEC@SECONDS with a unit of the scenario "
                      "(APS, CCD), arcsec above 0 and at most 3600, and a period from 15 to "
                      "86400 s");
  }
  sim::TrackerSpec& unit = *v->unit;
  const double z_ratio = unit.noise_arcsec.z / unit.noise_arcsec.x;
  unit.slow_error_arcsec = {arcsec, arcsec, arcsec * z_ratio};
  unit.slow_error_period_s = period_s;
  return {};
}

// x, y and z amplitudes for a unit: `arcsec` on x and y, its z/x noise ratio on z.
analysis::Axes in_noise_proportions(const sim::TrackerSpec& unit, double arcsec) {
  return {arcsec, arcsec, arcsec * unit.noise_arcsec.z / unit.noise_arcsec.x};
}

// --thermal UNIT=ARCSEC[@AXIS]: the orbit-period thermal term.
Result<void> apply_thermal(const std::string& e, sim::Scenario& scenario) {
  const auto at = e.find('@');
  const std::string axis = at == std::string::npos ? "" : e.substr(at + 1);
  const std::optional<UnitValue> v = unit_value(e.substr(0, at), scenario);
  const bool ok = v && v->value >= 0 && v->value <= 3600 &&
                  (axis.empty() || axis == "x" || axis == "y" || axis == "z");
  if (!ok) {
    return make_error("--thermal " + e +
                      ": give UNIT=ARCSEC or UNIT=ARCSEC@AXIS with a unit of the scenario "
                      "(APS, CCD), arcsec from 0 to 3600 and an axis x, y or z");
  }
  v->unit->thermal_error_arcsec = v->value;
  if (!axis.empty()) {
    v->unit->thermal_axis = {axis == "x" ? 1.0 : 0.0, axis == "y" ? 1.0 : 0.0,
                             axis == "z" ? 1.0 : 0.0};
  }
  return {};
}

// --fov-error UNIT=ARCSEC[@DEG]: the field-of-view error, of an angular period.
Result<void> apply_fov_error(const std::string& e, sim::Scenario& scenario) {
  const std::optional<UnitValue> v = unit_value(e, scenario);
  const double arcsec = v ? v->value : 0;
  const double deg = v && v->at ? *v->at : 0;
  const bool ok = v && arcsec >= 0 && arcsec <= 3600 && (!v->at || (deg >= 0.1 && deg <= 20));
  if (!ok) {
    return make_error("--fov-error " + e +
                      ": give UNIT=ARCSEC or UNIT=ARCSEC@DEGREES with a unit of the scenario "
                      "(APS, CCD), arcsec from 0 to 3600 and an angular period from 0.1 to 20 "
                      "degrees");
  }
  v->unit->fov_error_arcsec = in_noise_proportions(*v->unit, arcsec);
  if (v->at) {
    const double rate = sim::boresight_sky_rate_deg_s(scenario, *v->unit);
    if (!(rate > 0)) return make_error("--fov-error " + e + ": the boresight does not move");
    v->unit->fov_error_period_s = deg / rate;
  }
  return {};
}

// --stars UNIT=MEAN: the mean attitude star count.
Result<void> apply_stars(const std::string& e, sim::Scenario& scenario) {
  const std::optional<UnitValue> v = unit_value(e, scenario);
  if (!v || v->at || !(v->value >= 3) || v->value > 30) {
    return make_error("--stars " + e +
                      ": give UNIT=MEAN with a unit of the scenario (APS, CCD) and a mean from "
                      "3 to 30");
  }
  v->unit->mean_attitude_stars = v->value;
  return {};
}

// --gauss-markov UNIT=ARCSEC@S: a stochastic slow error.
Result<void> apply_gauss_markov(const std::string& e, sim::Scenario& scenario) {
  const std::optional<UnitValue> v = unit_value(e, scenario);
  const bool ok = v && v->value > 0 && v->value <= 3600 && v->at && *v->at >= 10 && *v->at <= 86400;
  if (!ok) {
    return make_error("--gauss-markov " + e +
                      ": give UNIT=ARCSEC@SECONDS with a unit of the scenario (APS, CCD), arcsec "
                      "above 0 and at most 3600, and a correlation time from 10 to 86400 s");
  }
  v->unit->gauss_markov_arcsec = in_noise_proportions(*v->unit, v->value);
  v->unit->gauss_markov_tau_s = *v->at;
  return {};
}

// --rate-swing PERCENT: the pitch rate's swing over the orbit.
Result<void> apply_rate_swing(const std::string& text, sim::Scenario& scenario) {
  double percent = 0;
  if (!read_number(text, percent) || !(percent >= 0) || percent > 5) {
    return make_error("--rate-swing " + text + ": give a percentage from 0 to 5");
  }
  scenario.pitch_rate_swing = percent / 100;
  return {};
}

struct ScenarioChoice {
  sim::Scenario scenario;
  double orbits = 0;
  std::uint64_t seed = 0;
};

// The scenario the flags describe; an error is a usage error.
Result<ScenarioChoice> choose_scenario(const SimulateFlags& f) {
  ScenarioChoice c;
  try {
    std::size_t used = 0;
    c.orbits = std::stod(f.orbits_text, &used);
    if (used != f.orbits_text.size() || !(c.orbits > 0) || c.orbits > 500)
      throw std::invalid_argument("");
  } catch (const std::exception&) {
    return make_error("--orbits " + f.orbits_text +
                      ": give a number above 0 and at most 500 (a month is 455)");
  }
  try {
    std::size_t used = 0;
    c.seed = std::stoull(f.seed_text, &used);
    if (used != f.seed_text.size()) throw std::invalid_argument("");
  } catch (const std::exception&) {
    return make_error("--seed " + f.seed_text + ": give a whole number");
  }
  c.scenario = sim::pujiang1_scenario(c.orbits, c.seed);
  if (!f.start_text.empty()) {
    const auto t = parse_time(f.start_text);
    if (!t) return t.failure().in("--start: ");
    c.scenario.start_time = t.value();
  }
  for (const std::string& n : f.noise) {
    if (auto r = apply_noise(n, c.scenario); !r) return r.failure();
  }
  for (const std::string& e : f.slow_error) {
    if (auto r = apply_slow_error(e, c.scenario); !r) return r.failure();
  }
  if (!f.rate_swing_text.empty()) {
    if (auto r = apply_rate_swing(f.rate_swing_text, c.scenario); !r) return r.failure();
  }
  for (const std::string& e : f.thermal) {
    if (auto r = apply_thermal(e, c.scenario); !r) return r.failure();
  }
  for (const std::string& e : f.fov_error) {
    if (auto r = apply_fov_error(e, c.scenario); !r) return r.failure();
  }
  for (const std::string& e : f.stars) {
    if (auto r = apply_stars(e, c.scenario); !r) return r.failure();
  }
  for (const std::string& e : f.gauss_markov) {
    if (auto r = apply_gauss_markov(e, c.scenario); !r) return r.failure();
  }
  if (!f.vary_text.empty()) {
    double spread = 0;
    if (!read_number(f.vary_text, spread) || !(spread >= 0) || spread > 1) {
      return make_error("--vary-systematics " + f.vary_text + ": give a spread from 0 to 1");
    }
    c.scenario.vary_systematics = spread;
  }
  return c;
}

// The directory a file goes to: it must exist, unless --create-dirs asks to make it
// (a mistyped path should be an error, not a new tree somewhere).
Result<void> make_directories(const std::filesystem::path& dir, bool create) {
  std::error_code ec;
  if (dir.empty() || std::filesystem::is_directory(dir, ec)) return {};
  if (!create) {
    return make_error(dir.string() + ": no such directory (give --create-dirs to make it)");
  }
  std::filesystem::create_directories(dir, ec);
  if (ec) return make_error("cannot make " + dir.string() + ": " + ec.message());
  return {};
}

// --out: the archive, in the mission's frames; its statistics go into the truth.
Result<void> write_archive_file(const SimulateFlags& f, std::uint64_t seed,
                                const sim::SimulatedData& data, nlohmann::json& truth) {
  auto mission = mission::load_mission_or_default(f.mission_path);
  if (!mission) return mission.failure();
  mission::MissionDictionary m = std::move(mission).value();
  if (f.randomize) m.frames.randomized = true;
  if (auto r = sim::check_archive_mission(data, m); !r)
    return r.failure().in("mission " + m.mission + ": ");
  if (auto r = make_directories(std::filesystem::path(f.out_path).parent_path(), f.create_dirs); !r)
    return r;
  sim::ArchiveStats stats;
  const bool ok = write_file(f.out_path, [&](std::ostream& o) {
    const sim::ByteSink out = [&](std::span<const std::uint8_t> b) {
      o.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
    };
    stats = f.packets ? sim::write_level0(data, m, out)
                      : sim::write_archive(data, m, {f.faults, seed}, out);
  });
  if (!ok) return make_error("cannot write " + f.out_path);
  truth["archive"] = archive_json(stats, m.frames.randomized);
  if (f.packets) truth["archive"]["format"] = "level-0 packets";
  return {};
}

// --csv-dir: samples.csv and dual.csv.
Result<void> write_csv_files(const SimulateFlags& f, const sim::SimulatedData& data) {
  if (auto r = make_directories(f.csv_dir, f.create_dirs); !r) return r;
  const std::filesystem::path dir(f.csv_dir);
  const bool ok =
      write_file(dir / "samples.csv",
                 [&](std::ostream& o) { csv::write_samples(o, data.units); }) &&
      write_file(dir / "dual.csv", [&](std::ostream& o) { csv::write_dual(o, data.dual); });
  if (!ok) return make_error("cannot write " + f.csv_dir);
  return {};
}

}  // namespace

int simulate_command(std::span<char* const> args) {
  SimulateFlags f;
  if (const auto done = parse_simulate_flags(args, f)) return *done;
  const auto choice = choose_scenario(f);
  if (!choice) {
    std::fprintf(stderr, "staracc simulate: %s\n", choice.error().c_str());
    return kExitUsage;
  }
  const sim::SimulatedData data = sim::simulate(choice.value().scenario);
  nlohmann::json truth = truth_json(data.truth);
  const bool archive = !f.out_path.empty();
  std::string truth_path = f.truth_path;
  if (truth_path.empty()) {
    truth_path = archive ? f.out_path + ".truth.json"
                         : (std::filesystem::path(f.csv_dir) / "truth.json").string();
  }
  auto written =
      archive ? write_archive_file(f, choice.value().seed, data, truth) : write_csv_files(f, data);
  if (written && !write_file(truth_path, [&](std::ostream& o) {
        o << truth.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
      })) {
    written = make_error("cannot write " + truth_path);
  }
  if (!written) {
    std::fprintf(stderr, "staracc simulate: %s\n", written.error().c_str());
    return kExitFailure;
  }
  std::size_t samples = 0;
  for (const auto& u : data.units) samples += u.attitude.size();
  // An archive carries the dual-unit samples only where the mission has their packet.
  const std::size_t dual =
      archive ? truth["archive"]["packets"]["dual"].get<std::size_t>() : data.dual.size();
  std::fprintf(
      stderr, "staracc simulate: %.2f orbit(s), %zu attitude samples, %zu dual samples -> %s\n",
      choice.value().orbits, samples, dual, archive ? f.out_path.c_str() : f.csv_dir.c_str());
  return kExitOk;
}

}  // namespace staracc::service
