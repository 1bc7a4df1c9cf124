// staracc simulate: a simulated PuJiang-1 data set with the truth it was made from.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "options.hpp"
#include "staracc/csv/samples_csv.hpp"
#include "staracc/sim/scenario.hpp"

namespace staracc::service {
namespace {

nlohmann::json truth_json(const sim::Truth& t) {
  nlohmann::json units = nlohmann::json::object();
  for (const sim::UnitTruth& u : t.units) {
    auto axes = [](const analysis::Axes& a) { return nlohmann::json{{"x", a.x}, {"y", a.y}, {"z", a.z}}; };
    units[u.name] = {{"noise_3sigma_arcsec", axes(u.noise_3sigma_arcsec)},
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

bool write_file(const std::filesystem::path& path, const auto& write) {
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
  std::string csv_dir, truth_path, orbits_text = "1", seed_text = "1";
  OptionParser p("staracc simulate --csv-dir DIR [--truth FILE] [--orbits N] [--seed S]",
                 "Simulates PuJiang-1's two star trackers on an Earth-pointing orbit (ICD section 5):\n"
                 "APS and CCD 25.91 deg apart, each exposing at its own period (330 and 247 ms),\n"
                 "white noise scaled with the star count, field-of-view-period errors, an orbit-\n"
                 "period thermal term and two invalid minutes of the CCD per orbit. Writes\n"
                 "DIR/samples.csv and DIR/dual.csv for 'staracc analyze', and DIR/truth.json.");
  p.value("csv-dir", "DIR", "write samples.csv, dual.csv and truth.json here (made if missing)", &csv_dir);
  p.value("truth", "FILE", "write the truth JSON here instead of DIR/truth.json", &truth_path);
  p.value("orbits", "N", "how many 95 min orbits (default 1; fractions allowed)", &orbits_text);
  p.value("seed", "S", "random seed (default 1); the same seed gives the same data", &seed_text);
  const auto parsed = p.parse(args);
  if (!parsed) {
    std::fprintf(stderr, "staracc simulate: %s\n", parsed.error().c_str());
    return kExitUsage;
  }
  if (!parsed.value()) {
    std::fputs(p.help().c_str(), stdout);
    return kExitOk;
  }
  if (csv_dir.empty()) {
    std::fprintf(stderr, "staracc simulate: give --csv-dir DIR (see --help)\n");
    return kExitUsage;
  }
  double orbits = 0;
  std::uint64_t seed = 0;
  try {
    std::size_t used = 0;
    orbits = std::stod(orbits_text, &used);
    if (used != orbits_text.size() || !(orbits > 0) || orbits > 400) throw std::invalid_argument("");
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

  std::error_code ec;
  std::filesystem::create_directories(csv_dir, ec);
  if (ec) {
    std::fprintf(stderr, "staracc simulate: cannot make %s: %s\n", csv_dir.c_str(), ec.message().c_str());
    return kExitFailure;
  }
  const sim::SimulatedData data = sim::simulate(sim::pujiang1_scenario(orbits, seed));
  const std::filesystem::path dir(csv_dir);
  const std::filesystem::path truth = truth_path.empty() ? dir / "truth.json" : std::filesystem::path(truth_path);
  const bool ok =
      write_file(dir / "samples.csv", [&](std::ostream& o) { csv::write_samples(o, data.units); }) &&
      write_file(dir / "dual.csv", [&](std::ostream& o) { csv::write_dual(o, data.dual); }) &&
      write_file(truth, [&](std::ostream& o) { o << truth_json(data.truth).dump(2) << '\n'; });
  if (!ok) {
    std::fprintf(stderr, "staracc simulate: cannot write into %s\n", csv_dir.c_str());
    return kExitFailure;
  }
  std::size_t samples = 0;
  for (const auto& u : data.units) samples += u.attitude.size();
  std::fprintf(stderr, "staracc simulate: %.2f orbit(s), %zu attitude samples, %zu dual samples -> %s\n",
               orbits, samples, data.dual.size(), csv_dir.c_str());
  return kExitOk;
}

}  // namespace staracc::service
