#include "staracc/mission/dictionary.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "staracc/core/text.hpp"

namespace staracc::mission {
namespace {

using nlohmann::json;

const std::map<std::string, Role>& role_names() {
  static const std::map<std::string, Role> names{{"time", Role::kTime},
                                                 {"q0", Role::kQ0},
                                                 {"q1", Role::kQ1},
                                                 {"q2", Role::kQ2},
                                                 {"q3", Role::kQ3},
                                                 {"valid", Role::kValid},
                                                 {"mode", Role::kMode},
                                                 {"roll_deg", Role::kRollDeg},
                                                 {"pitch_deg", Role::kPitchDeg},
                                                 {"yaw_deg", Role::kYawDeg},
                                                 {"gray_dn", Role::kGrayDn},
                                                 {"detected", Role::kDetected},
                                                 {"guide", Role::kGuide},
                                                 {"attitude_stars", Role::kAttitudeStars},
                                                 {"mount_temp_c", Role::kMountTempC},
                                                 {"detector_temp_c", Role::kDetectorTempC},
                                                 {"integration_ms", Role::kIntegrationMs},
                                                 {"orbit", Role::kOrbit},
                                                 {"arg_lat_deg", Role::kArgLatDeg},
                                                 {"time_a", Role::kTimeA},
                                                 {"qa0", Role::kQa0},
                                                 {"qa1", Role::kQa1},
                                                 {"qa2", Role::kQa2},
                                                 {"qa3", Role::kQa3},
                                                 {"valid_a", Role::kValidA},
                                                 {"time_b", Role::kTimeB},
                                                 {"qb0", Role::kQb0},
                                                 {"qb1", Role::kQb1},
                                                 {"qb2", Role::kQb2},
                                                 {"qb3", Role::kQb3},
                                                 {"valid_b", Role::kValidB}};
  return names;
}

// The roles a packet of each kind must carry; aux packets need only a time.
std::vector<Role> required_roles(PacketKind kind) {
  switch (kind) {
    case PacketKind::kAttitude:
      return {Role::kTime, Role::kQ0, Role::kQ1, Role::kQ2, Role::kQ3, Role::kValid, Role::kMode};
    case PacketKind::kOrbitAngles:
      return {Role::kTime, Role::kRollDeg, Role::kPitchDeg, Role::kYawDeg, Role::kValid};
    case PacketKind::kAux:
      return {Role::kTime};
    case PacketKind::kDual:
      return {Role::kTime, Role::kOrbit, Role::kArgLatDeg, Role::kTimeA,  Role::kQa0,
              Role::kQa1,  Role::kQa2,   Role::kQa3,       Role::kValidA, Role::kTimeB,
              Role::kQb0,  Role::kQb1,   Role::kQb2,       Role::kQb3,    Role::kValidB};
  }
  return {};
}

// Validation that names the place of every error: "file: packets[2].fields[1].offset: ...".
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw std::runtime_error(file_ + ": " + path + ": " + what);
  }

  const json& member(const json& obj, const std::string& path, const char* key) const {
    if (!obj.is_object()) fail(path, "must be an object");
    auto it = obj.find(key);
    if (it == obj.end()) fail(path.empty() ? key : path + "." + key, "is missing");
    return *it;
  }

  std::string text(const json& obj, const std::string& path, const char* key) const {
    const json& v = member(obj, path, key);
    if (!v.is_string()) fail(join(path, key), "must be a string");
    return v.get<std::string>();
  }

  double number(const json& obj, const std::string& path, const char* key) const {
    const json& v = member(obj, path, key);
    if (!v.is_number()) fail(join(path, key), "must be a number");
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(join(path, key), "must be a finite number");
    return x;
  }

  // A number in [lo, hi], or in (lo, hi] with `open_low`: the ranges in which the
  // methods and the time conversions are defined.
  double number_in(const json& obj, const std::string& path, const char* key, double lo, double hi,
                   bool open_low, const char* meaning) const {
    const double x = number(obj, path, key);
    if (x < lo || x > hi || (open_low && x == lo)) {
      fail(join(path, key), format(x) + " is outside " + (open_low ? "(" : "[") + format(lo) +
                                ", " + format(hi) + "]: " + meaning);
    }
    return x;
  }

  static std::string format(double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%.10g", x);
    return b;
  }

  // A misspelt key would otherwise be ignored and its default used in silence.
  void only(const json& obj, const std::string& path,
            std::initializer_list<const char*> keys) const {
    if (!obj.is_object()) fail(path.empty() ? "(top)" : path, "must be an object");
    for (const auto& [k, v] : obj.items()) {
      bool known = false;
      for (const char* key : keys) known = known || k == key;
      if (!known) fail(join(path, k.c_str()), "unknown key");
    }
  }

  // Names end up in JSON, file names and log lines: UTF-8, printable, not empty.
  std::string name(const json& obj, const std::string& path, const char* key) const {
    std::string n = text(obj, path, key);
    if (n.empty() || n.size() > 64 || !is_valid_utf8(n))
      fail(join(path, key), "must be 1 to 64 characters of UTF-8");
    for (const char ch : n) {
      const auto c = static_cast<unsigned char>(ch);
      if (c < 0x20 || c == 0x7F) fail(join(path, key), "must not hold control characters");
    }
    return n;
  }

  std::uint64_t whole(const json& obj, const std::string& path, const char* key, std::uint64_t lo,
                      std::uint64_t hi) const {
    const json& v = member(obj, path, key);
    if (!v.is_number_unsigned()) fail(join(path, key), "must be a whole number");
    const auto x = v.get<std::uint64_t>();
    if (x < lo || x > hi) {
      fail(join(path, key),
           std::to_string(x) + " is outside " + std::to_string(lo) + ".." + std::to_string(hi));
    }
    return x;
  }

  static std::string join(const std::string& path, const char* key) {
    return path.empty() ? key : path + "." + key;
  }

 private:
  std::string file_;
};

std::uint16_t parse_apid(const Reader& r, const json& p, const std::string& path) {
  const json& v = r.member(p, path, "apid");
  std::uint64_t apid = 0;
  if (v.is_string()) {
    const std::string s = v.get<std::string>();
    char* end = nullptr;
    apid = std::strtoull(s.c_str(), &end, 0);
    if (s.empty() || *end != '\0')
      r.fail(path + ".apid", "'" + s + "' is not a number such as \"0x101\"");
  } else if (v.is_number_unsigned()) {
    apid = v.get<std::uint64_t>();
  } else {
    r.fail(path + ".apid", "must be a number or a string such as \"0x101\"");
  }
  if (apid >= 0x7FF) r.fail(path + ".apid", "must be below 0x7FF (0x7FF is the idle packet)");
  return static_cast<std::uint16_t>(apid);
}

// Unix times of 1958-01-01 and 2100-01-01: the CCSDS epochs' range, and beyond it a
// time code's epoch is a typo (1e300 once gave dates in the year -292,275,055).
constexpr double kEarliestEpoch = -378691200.0;
constexpr double kLatestEpoch = 4102444800.0;

// "link": the TM frames (ICD §2).
void parse_link(const json& j, const Reader& r, MissionDictionary& m) {
  const json& link = r.member(j, "", "link");
  r.only(link, "link", {"frame_length", "spacecraft_id", "randomized", "idle_vc"});
  m.frame_length = r.whole(link, "link", "frame_length", 16, 2048);
  m.spacecraft_id = static_cast<std::uint16_t>(r.whole(link, "link", "spacecraft_id", 0, 1023));
  const json& rnd = r.member(link, "link", "randomized");
  if (!rnd.is_boolean()) r.fail("link.randomized", "must be true or false");
  m.randomized = rnd.get<bool>();
  m.idle_vc = static_cast<std::uint8_t>(r.whole(link, "link", "idle_vc", 0, 7));
}

// "time": the packets' time code and its epoch.
void parse_time(const json& j, const Reader& r, MissionDictionary& m) {
  const json& time = r.member(j, "", "time");
  r.only(time, "time", {"code", "epoch_unix"});
  if (r.text(time, "time", "code") != "cuc42")
    r.fail("time.code", "only \"cuc42\" (CUC 4+2 bytes) is supported");
  m.time_epoch_unix = r.number_in(time, "time", "epoch_unix", kEarliestEpoch, kLatestEpoch, false,
                                  "an epoch from 1958-01-01 to 2100-01-01 in unix seconds");
}

// "units": each star tracker, its name unique and its pair role (A or B) unique.
void parse_units(const json& j, const Reader& r, MissionDictionary& m) {
  const json& units = r.member(j, "", "units");
  if (!units.is_array() || units.empty()) r.fail("units", "must be a non-empty array");
  for (std::size_t i = 0; i < units.size(); ++i) {
    const std::string path = "units[" + std::to_string(i) + "]";
    r.only(units[i], path, {"name", "role", "integration_ms"});
    const std::string role = r.text(units[i], path, "role");
    UnitInfo u{r.name(units[i], path, "name"), role == "B" ? PairRole::kB : PairRole::kA,
               r.number_in(units[i], path, "integration_ms", 0, 10000, true,
                           "an exposure in milliseconds")};
    if (role != "A" && role != "B") {
      r.fail(path + ".role", "must be \"A\" or \"B\"");
    } else {
      for (const UnitInfo& other : m.units) {
        if (other.role == u.role)
          r.fail(path + ".role", "unit '" + other.name + "' already has role " + role);
      }
    }
    if (m.unit_index(u.name)) r.fail(path + ".name", "unit '" + u.name + "' appears twice");
    m.units.push_back(u);
  }
}

// One field of a packet at `fpath`: inside the packet's user data, and a time only
// as cuc42.
Field parse_field(const json& fj, const std::string& fpath, const Reader& r,
                  const PacketLayout& p) {
  static const std::map<std::string, FieldType> types{
      {"u8", FieldType::kU8},   {"u16", FieldType::kU16}, {"u32", FieldType::kU32},
      {"i16", FieldType::kI16}, {"i32", FieldType::kI32}, {"cuc42", FieldType::kCuc42}};
  Field f;
  r.only(fj, fpath, {"name", "offset", "type", "scale", "role", "description"});
  f.name = r.text(fj, fpath, "name");
  f.offset = r.whole(fj, fpath, "offset", 0, 65535);
  const std::string type = r.text(fj, fpath, "type");
  if (!types.count(type))
    r.fail(fpath + ".type", "'" + type + "' is not u8, u16, u32, i16, i32 or cuc42");
  f.type = types.at(type);
  if (fj.contains("scale")) {
    f.scale = r.number(fj, fpath, "scale");
    // raw × scale and, encoding, value / scale must stay finite and their
    // conversion to the field's integer defined.
    if (!(std::fabs(f.scale) >= 1e-15 && std::fabs(f.scale) <= 1e15)) {
      r.fail(fpath + ".scale",
             Reader::format(f.scale) + " must be from 1e-15 to 1e15 in magnitude");
    }
  }
  const std::string role = r.text(fj, fpath, "role");
  if (!role_names().count(role)) r.fail(fpath + ".role", "'" + role + "' is not a known role");
  f.role = role_names().at(role);
  if (f.offset + field_size(f.type) > p.user_data_length) {
    r.fail(fpath + ".offset",
           "the field ends at byte " + std::to_string(f.offset + field_size(f.type)) +
               ", past the user data length " + std::to_string(p.user_data_length));
  }
  if ((f.role == Role::kTime || f.role == Role::kTimeA || f.role == Role::kTimeB) &&
      f.type != FieldType::kCuc42) {
    r.fail(fpath + ".type", "a time must be cuc42");
  }
  return f;
}

// The fields of a packet: each role once, and every role its kind needs.
void parse_fields(const json& pj, const std::string& path, const std::string& kind, const Reader& r,
                  PacketLayout& p) {
  const json& fields = r.member(pj, path, "fields");
  if (!fields.is_array()) r.fail(path + ".fields", "must be an array");
  std::array<bool, kRoleCount> seen{};
  for (std::size_t k = 0; k < fields.size(); ++k) {
    const std::string fpath = path + ".fields[" + std::to_string(k) + "]";
    Field f = parse_field(fields[k], fpath, r, p);
    if (seen[static_cast<std::size_t>(f.role)])
      r.fail(fpath + ".role",
             "'" + r.text(fields[k], fpath, "role") + "' appears twice in the packet");
    seen[static_cast<std::size_t>(f.role)] = true;
    p.fields.push_back(std::move(f));
  }
  for (Role need : required_roles(p.kind)) {
    if (seen[static_cast<std::size_t>(need)]) continue;
    for (const auto& [name, role] : role_names()) {
      if (role != need) continue;
      const char* article =
          kind == "attitude" || kind == "aux" || kind == "orbit_angles" ? "an " : "a ";
      r.fail(path + ".fields", article + kind + " packet needs a field with role '" + name + "'");
    }
  }
}

// "packets": each APID once, its kind, its unit (but for dual packets), its fields.
void parse_packets(const json& j, const Reader& r, MissionDictionary& m) {
  const json& packets = r.member(j, "", "packets");
  if (!packets.is_array()) r.fail("packets", "must be an array");
  static const std::map<std::string, PacketKind> kinds{{"attitude", PacketKind::kAttitude},
                                                       {"orbit_angles", PacketKind::kOrbitAngles},
                                                       {"aux", PacketKind::kAux},
                                                       {"dual", PacketKind::kDual}};
  for (std::size_t i = 0; i < packets.size(); ++i) {
    const std::string path = "packets[" + std::to_string(i) + "]";
    const json& pj = packets[i];
    r.only(pj, path, {"apid", "kind", "unit", "user_data_length", "fields", "description"});
    PacketLayout p;
    p.apid = parse_apid(r, pj, path);
    if (m.find(p.apid)) r.fail(path + ".apid", "APID appears twice");
    const std::string kind = r.text(pj, path, "kind");
    if (!kinds.count(kind))
      r.fail(path + ".kind", "'" + kind + "' is not attitude, orbit_angles, aux or dual");
    p.kind = kinds.at(kind);
    if (p.kind != PacketKind::kDual) {
      const std::string unit = r.text(pj, path, "unit");
      const auto u = m.unit_index(unit);
      if (!u) r.fail(path + ".unit", "'" + unit + "' is not one of the units");
      p.unit = *u;
    }
    p.user_data_length = r.whole(pj, path, "user_data_length", 1, 65536 - 6);
    parse_fields(pj, path, kind, r, p);
    m.packets.push_back(std::move(p));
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
  r.only(c, "constants",
         {"nominal_inter_boresight_deg", "sky_rate_deg_s", "orbit_period_s",
          "nominal_sample_period_s", "dual_sample_period_s", "angle_3sigma_limit_arcsec",
          "nea_spec_arcsec", "lsfe_spec_arcsec", "mount_temp_range_c"});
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

MissionDictionary parse(const json& j, const Reader& r) {
  MissionDictionary m;
  r.only(j, "", {"mission", "description", "link", "time", "units", "packets", "constants"});
  m.mission = r.name(j, "", "mission");
  parse_link(j, r, m);
  parse_time(j, r, m);
  parse_units(j, r, m);
  parse_packets(j, r, m);
  parse_constants(j, r, m.constants);
  return m;
}

}  // namespace

std::size_t field_size(FieldType type) {
  switch (type) {
    case FieldType::kU8:
      return 1;
    case FieldType::kU16:
    case FieldType::kI16:
      return 2;
    case FieldType::kU32:
    case FieldType::kI32:
      return 4;
    case FieldType::kCuc42:
      return 6;
  }
  return 0;
}

const PacketLayout* MissionDictionary::find(std::uint16_t apid) const {
  for (const PacketLayout& p : packets) {
    if (p.apid == apid) return &p;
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

Result<MissionDictionary> parse_mission(const std::string& json_text, const std::string& name) {
  const json j = json::parse(json_text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return make_error(name + ": not valid JSON");
  try {
    return parse(j, Reader(name));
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

Result<MissionDictionary> load_mission_or_default(const std::string& path) {
  return path.empty() ? default_mission() : load_mission(path);
}

}  // namespace staracc::mission
