// SPDX-License-Identifier: Apache-2.0
#include "staracc/mission/dictionary.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "names.hpp"
#include "parsers.hpp"
#include "staracc/core/data_dir.hpp"

namespace staracc::mission {
namespace {

using parse::json;
using parse::Reader;

// "link.reed_solomon": {"interleave": I}; the virtual fill follows from the frame length.
void parse_reed_solomon(const json& link, const Reader& r, FrameSettings& f) {
  const json& rs = link["reed_solomon"];
  r.only(rs, "link.reed_solomon", {"interleave"});
  f.rs_interleave = static_cast<unsigned>(r.whole(rs, "link.reed_solomon", "interleave", 1, 8));
  const std::size_t i = f.rs_interleave;
  if (f.frame_length % i != 0 || f.frame_length / i > 223 || f.frame_length / i < 33)
    r.fail("link.frame_length",
           std::to_string(f.frame_length) + " is not (223 - q) x " + std::to_string(i) +
               " for a virtual fill q from 0 to 190 (CCSDS 131.0-B Reed-Solomon)");
  f.rs_virtual_fill = static_cast<unsigned>(223 - f.frame_length / i);
}

// "link": what arrives (level-0 packets or CADUs), the transfer frames and their coding.
void parse_link(const json& j, const Reader& r, MissionDictionary& m) {
  const json& link = r.member(j, "", "link");
  r.only(link, "link",
         {"input", "frame_type", "frame_length", "spacecraft_id", "randomized", "idle_vc", "fecf",
          "insert_zone", "ocf", "reed_solomon"});
  if (link.contains("input"))
    m.input = r.one_of(link, "link", "input", parse::kInputNames, "\"cadu\" or \"packets\"");
  FrameSettings& f = m.frames;
  if (link.contains("frame_type"))
    f.type = r.one_of(link, "link", "frame_type", parse::kFrameTypeNames, "\"tm\" or \"aos\"");
  const bool aos = f.type == FrameType::kAos;
  // A level-0 mission may leave out the frames; CADUs cannot be read without them.
  if (m.input == Input::kCadu || link.contains("spacecraft_id"))
    f.spacecraft_id =
        static_cast<std::uint16_t>(r.whole(link, "link", "spacecraft_id", 0, aos ? 255 : 1023));
  if (link.contains("frame_length"))
    f.frame_length = r.whole(link, "link", "frame_length", 16, 2048);
  auto flag = [&](const char* key, bool& out) {
    if (!link.contains(key)) return;
    if (!link[key].is_boolean()) r.fail(std::string("link.") + key, "must be true or false");
    out = link[key].get<bool>();
  };
  flag("randomized", f.randomized);
  flag("fecf", f.fecf);
  f.idle_vc = aos ? 63 : 7;
  if (link.contains("idle_vc"))
    f.idle_vc = static_cast<std::uint8_t>(r.whole(link, "link", "idle_vc", 0, aos ? 63 : 7));
  if (!aos && (link.contains("insert_zone") || link.contains("ocf")))
    r.fail(link.contains("ocf") ? "link.ocf" : "link.insert_zone",
           "belongs to AOS frames (\"frame_type\": \"aos\"); a TM frame says it in its header");
  if (link.contains("insert_zone")) f.insert_zone = r.whole(link, "link", "insert_zone", 0, 64);
  flag("ocf", f.ocf);
  if (link.contains("reed_solomon")) parse_reed_solomon(link, r, f);
  if (!f.fecf && f.rs_interleave == 0)
    r.fail("link.fecf", "frames with neither a FECF nor Reed-Solomon could not be checked");
  const std::size_t overhead =
      6 + (aos ? f.insert_zone + 2 + (f.ocf ? 4 : 0) : 0) + (f.fecf ? 2 : 0);
  if (f.frame_length < overhead + 8)
    r.fail("link.frame_length", "leaves no room for packets after the headers");
}

// "units": each star tracker, its name unique, its pair role (A or B, or none) unique,
// its nominal sampling period.
void parse_units(const json& j, const Reader& r, MissionDictionary& m) {
  const json& units = r.member(j, "", "units");
  if (!units.is_array() || units.empty()) r.fail("units", "must be a non-empty array");
  for (std::size_t i = 0; i < units.size(); ++i) {
    const std::string path = "units[" + std::to_string(i) + "]";
    r.only(units[i], path, {"name", "role", "integration_ms", "period_s", "description"});
    UnitInfo u;
    u.name = r.name(units[i], path, "name");
    if (m.unit_index(u.name)) r.fail(path + ".name", "unit '" + u.name + "' appears twice");
    if (units[i].contains("role")) {
      const std::string role = r.text(units[i], path, "role");
      if (role != "A" && role != "B") r.fail(path + ".role", "must be \"A\" or \"B\"");
      u.role = role == "B" ? PairRole::kB : PairRole::kA;
      for (const UnitInfo& other : m.units) {
        if (other.role == u.role)
          r.fail(path + ".role", "unit '" + other.name + "' already has role " + role);
      }
    }
    if (units[i].contains("integration_ms"))
      u.integration_ms = r.number_in(units[i], path, "integration_ms", 0, 10000, true,
                                     "an exposure in milliseconds");
    u.period_s = units[i].contains("period_s")
                     ? r.number_in(units[i], path, "period_s", 0, 3600, true,
                                   "seconds, above 0 and at most an hour")
                     : -1;  // the constants' nominal_sample_period_s, once they are read
    m.units.push_back(u);
  }
}

// "constants.mount_temp_range_c": [low, high] in deg C.
void parse_temperature_range(const json& c, const Reader& r, MissionConstants& out) {
  const json& t = c["mount_temp_range_c"];
  if (!t.is_array() || t.size() != 2 || !t[0].is_number() || !t[1].is_number()) {
    r.fail("constants.mount_temp_range_c", "must be [low, high] in deg C");
  }
  out.mount_temp_range_c = {t[0].get<double>(), t[1].get<double>()};
  const auto [low, high] = out.mount_temp_range_c;
  if (!(low >= -273.15 && low < high && high <= 1000)) {
    r.fail("constants.mount_temp_range_c",
           "must be [low, high] with -273.15 <= low < high <= 1000");
  }
}

// "constants": the methods' and the alerts' numbers; each optional, its default the
// PuJiang-1 ICD's.
void parse_constants(const json& j, const Reader& r, MissionConstants& out) {
  if (!j.contains("constants")) return;
  const json& c = j["constants"];
  r.only(
      c, "constants",
      {"nominal_inter_boresight_deg", "sky_rate_deg_s", "orbit_period_s", "nominal_sample_period_s",
       "dual_sample_period_s", "window_s", "angle_3sigma_limit_arcsec", "nea_spec_arcsec",
       "lsfe_spec_arcsec", "mount_temp_range_c", "node_time", "launch_time", "future_margin_s",
       "coverage_min_share", "coverage_max_gap_s"});
  auto opt = [&](const char* key, double& value, double lo, double hi, const char* meaning) {
    if (c.contains(key)) value = r.number_in(c, "constants", key, lo, hi, true, meaning);
  };
  // Periods above 0 and below a day: 0 or -2 once made every figure null.
  opt("nominal_inter_boresight_deg", out.nominal_inter_boresight_deg, 0, 180,
      "an angle in degrees");
  opt("sky_rate_deg_s", out.sky_rate_deg_s, 0, 10, "a rate in degrees per second");
  opt("orbit_period_s", out.orbit_period_s, 0, 86400, "seconds, above 0 and at most a day");
  opt("nominal_sample_period_s", out.nominal_sample_period_s, 0, 3600,
      "seconds, above 0 and at most an hour");
  opt("dual_sample_period_s", out.dual_sample_period_s, 0, 3600,
      "seconds, above 0 and at most an hour");
  opt("window_s", out.window_s, 0, 86400, "seconds, above 0 and at most a day");
  if (c.contains("node_time")) out.node_unix = parse::parse_epoch(c, "constants", "node_time", r);
  if (c.contains("launch_time"))
    out.launch_unix = parse::parse_epoch(c, "constants", "launch_time", r);
  opt("future_margin_s", out.future_margin_s, 0, 366 * 86400.0,
      "seconds, above 0 and at most a year");
  opt("coverage_min_share", out.coverage_min_share, 0, 1, "a share above 0 and at most 1");
  opt("coverage_max_gap_s", out.coverage_max_gap_s, 0, 86400, "seconds, above 0 and at most a day");
  opt("angle_3sigma_limit_arcsec", out.angle_3sigma_limit_arcsec, 0, 3600, "arcseconds");
  auto axes = [&](const char* key, std::array<double, 3>& value) {
    if (!c.contains(key)) return;
    const std::string p = std::string("constants.") + key;
    r.only(c[key], p, {"x", "y", "z"});
    for (int a = 0; a < 3; ++a) {
      const char* axis = a == 0 ? "x" : a == 1 ? "y" : "z";
      value[static_cast<std::size_t>(a)] =
          r.number_in(c[key], p, axis, 0, 36000, true, "arcseconds");
    }
  };
  axes("nea_spec_arcsec", out.nea_spec_arcsec);
  axes("lsfe_spec_arcsec", out.lsfe_spec_arcsec);
  if (c.contains("mount_temp_range_c")) parse_temperature_range(c, r, out);
}

// What holds across sections: a dual packet needs the pair, every unit an attitude
// packet, and a unit without a period of its own the mission's nominal one.
void check_whole(const Reader& r, MissionDictionary& m) {
  for (std::size_t i = 0; i < m.units.size(); ++i) {
    UnitInfo& u = m.units[i];
    if (u.period_s < 0) u.period_s = m.constants.nominal_sample_period_s;
    // The sliding fit of degree 7 needs more samples than coefficients (METHODS §3).
    if (m.constants.window_s / u.period_s < 10)
      r.fail("units[" + std::to_string(i) + "].period_s", "the window of " +
                                                              Reader::format(m.constants.window_s) +
                                                              " s holds fewer than 10 "
                                                              "samples of " +
                                                              Reader::format(u.period_s) + " s");
  }
  for (std::size_t i = 0; i < m.packets.size(); ++i) {
    if (m.packets[i].kind == PacketKind::kDual && (m.unit_a().empty() || m.unit_b().empty()))
      r.fail("packets[" + std::to_string(i) + "].kind",
             "a dual packet needs a unit of role A and one of role B");
  }
  for (std::size_t u = 0; u < m.units.size(); ++u) {
    bool has_attitude = false;
    for (const PacketLayout& p : m.packets)
      has_attitude = has_attitude || (p.kind == PacketKind::kAttitude && p.unit == u);
    if (!has_attitude)
      r.fail("units[" + std::to_string(u) + "]",
             "unit '" + m.units[u].name + "' has no attitude packet");
  }
}

MissionDictionary parse_dictionary(const json& j, const Reader& r) {
  MissionDictionary m;
  if (j.is_object() && j.contains("time"))
    r.fail("time",
           "the time code is now a field's type, \"cuc\", \"cds\" or \"calendar\" "
           "(docs/link.md)");
  r.only(j, "", {"mission", "description", "link", "units", "packets", "constants"});
  m.mission = r.name(j, "", "mission");
  parse_link(j, r, m);
  parse_units(j, r, m);
  parse::parse_packets(j, r, m);
  parse_constants(j, r, m.constants);
  check_whole(r, m);
  return m;
}

}  // namespace

const PacketLayout* MissionDictionary::find(std::uint16_t apid) const {
  for (const PacketLayout& p : packets) {
    if (p.apid == apid) return &p;
  }
  return nullptr;
}

const PacketLayout* MissionDictionary::packet_of(PacketKind kind, std::size_t unit) const {
  for (const PacketLayout& p : packets) {
    if (p.kind == kind && (kind == PacketKind::kDual || p.unit == unit)) return &p;
  }
  return nullptr;
}

std::optional<std::size_t> MissionDictionary::unit_index(const std::string& name) const {
  for (std::size_t i = 0; i < units.size(); ++i) {
    if (units[i].name == name) return i;
  }
  return std::nullopt;
}

std::string MissionDictionary::unit_a() const {
  for (const UnitInfo& u : units) {
    if (u.role == PairRole::kA) return u.name;
  }
  return {};
}

std::string MissionDictionary::unit_b() const {
  for (const UnitInfo& u : units) {
    if (u.role == PairRole::kB) return u.name;
  }
  return {};
}

std::optional<Input> parse_input(std::string_view name) { return parse::kInputNames.parse(name); }

Result<MissionDictionary> parse_mission(const std::string& json_text, const std::string& name) {
  const json j = json::parse(json_text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return make_error(name + ": not valid JSON");
  try {
    MissionDictionary m = parse_dictionary(j, Reader(name));
    m.json = json_text;
    return m;
  } catch (const std::runtime_error& e) {
    return make_error(e.what());
  } catch (const std::exception& e) {
    return make_error(name + ": " + e.what());
  }
}

Result<MissionDictionary> load_mission(const std::string& path) {
  std::ifstream in(path);
  if (!in) return make_error(path + ": cannot open the mission dictionary");
  std::stringstream text;
  text << in.rdbuf();
  return parse_mission(text.str(), path);
}

Result<MissionDictionary> default_mission() {
  if (const char* env = std::getenv("STARACC_MISSION"); env != nullptr && *env != '\0')
    return load_mission(env);
  return parse_mission(builtin_mission_json(), "built-in pujiang1.json");
}

namespace {

bool is_a_name(const std::string& s) {
  return s.find('/') == std::string::npos && !s.ends_with(".json");
}

std::optional<std::filesystem::path> missions_dir() {
  auto data = data_dir();
  if (!data) return std::nullopt;
  return *data / "missions";
}

}  // namespace

std::vector<std::string> installed_missions() {
  std::vector<std::string> names;
  const auto dir = missions_dir();
  std::error_code ec;
  if (!dir || !std::filesystem::is_directory(*dir, ec)) return names;
  for (const auto& entry : std::filesystem::directory_iterator(*dir, ec)) {
    if (entry.path().extension() == ".json") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

Result<MissionDictionary> load_mission_or_default(const std::string& path_or_name) {
  if (path_or_name.empty()) return default_mission();
  // A file of that name in the working directory is what the user meant.
  std::error_code ec;
  if (!is_a_name(path_or_name) || std::filesystem::is_regular_file(path_or_name, ec)) {
    return load_mission(path_or_name);
  }
  const auto dir = missions_dir();
  if (!dir) {
    return make_error(
        "no mission dictionary named '" + path_or_name +
        "': no installed data directory (set STARACC_DATA_DIR, or give a file's path)");
  }
  const std::filesystem::path file = *dir / (path_or_name + ".json");
  if (!std::filesystem::is_regular_file(file, ec)) {
    std::string known;
    for (const std::string& n : installed_missions()) {
      if (!known.empty()) known += ", ";
      known += n;
    }
    return make_error("no mission dictionary named '" + path_or_name + "' in " + dir->string() +
                      (known.empty() ? " (none installed)" : " (installed: " + known + ")"));
  }
  return load_mission(file.string());
}

}  // namespace staracc::mission
