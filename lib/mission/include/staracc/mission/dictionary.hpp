#pragma once
// The mission dictionary: what a satellite's downlink looks like (frame length,
// spacecraft id, randomisation) and where each value the engine needs sits in which
// packet. The decoder and the encoder are driven by it; another satellite is another
// JSON file, not another build. The PuJiang-1 file is schema/missions/pujiang1.json.
// What the dictionary implies for the accuracy methods is in method_options.hpp, for
// the alert rules in alerts::default_alert_config.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "staracc/core/result.hpp"

namespace staracc::mission {

// What a packet field means to the engine.
enum class Role : std::uint8_t {
  kTime,
  kQ0,
  kQ1,
  kQ2,
  kQ3,
  kValid,
  kMode,  // attitude
  kRollDeg,
  kPitchDeg,
  kYawDeg,  // orbit-frame angles
  kGrayDn,
  kDetected,
  kGuide,
  kAttitudeStars,
  kMountTempC,
  kDetectorTempC,
  kIntegrationMs,  // auxiliary
  kOrbit,
  kArgLatDeg,
  kTimeA,
  kQa0,
  kQa1,
  kQa2,
  kQa3,
  kValidA,  // dual-unit
  kTimeB,
  kQb0,
  kQb1,
  kQb2,
  kQb3,
  kValidB,
  kCount
};
inline constexpr std::size_t kRoleCount = static_cast<std::size_t>(Role::kCount);

enum class FieldType : std::uint8_t { kU8, kU16, kU32, kI16, kI32, kCuc42 };

// The size in bytes of a field of this type.
std::size_t field_size(FieldType type);

struct Field {
  std::string name;
  std::size_t offset = 0;  // from the start of the user data field
  FieldType type = FieldType::kU8;
  double scale = 1.0;  // value = raw × scale (CUC times: seconds, scale unused)
  Role role = Role::kTime;
};

enum class PacketKind : std::uint8_t { kAttitude, kOrbitAngles, kAux, kDual };

struct PacketLayout {
  std::uint16_t apid = 0;
  PacketKind kind = PacketKind::kAttitude;
  std::size_t unit = 0;  // index into MissionDictionary::units (not for kDual)
  std::size_t user_data_length = 0;
  std::vector<Field> fields;
};

// Which quaternion of the dual-unit sample (ICD §4.3) is a unit's: "A" or "B" in the
// dictionary.
enum class PairRole : std::uint8_t { kA, kB };

struct UnitInfo {
  std::string name;
  PairRole role = PairRole::kA;
  double integration_ms = 0;
};

struct MissionConstants {
  double nominal_inter_boresight_deg = 25.91;
  double sky_rate_deg_s = 0.06;
  double orbit_period_s = 5700;
  std::array<double, 3> nea_spec_arcsec{5, 5, 35};
  std::array<double, 3> lsfe_spec_arcsec{4, 4, 30};
  std::array<double, 2> mount_temp_range_c{-15, 5};
  // Not in the ICD: what the inter-boresight angle 3σ may reach with both units at
  // specification (docs/alerts.md derives the PuJiang-1 figure).
  double angle_3sigma_limit_arcsec = 12.5;
  double nominal_sample_period_s = 2.0;
  double dual_sample_period_s = 16.0;
};

struct MissionDictionary {
  std::string mission;
  std::size_t frame_length = 1024;  // TM transfer frame, bytes, without the sync marker
  std::uint16_t spacecraft_id = 0;
  bool randomized = false;
  std::uint8_t idle_vc = 7;
  double time_epoch_unix = 946684800.0;  // CUC epoch 2000-01-01T00:00:00Z, no leap seconds
  std::vector<UnitInfo> units;
  std::vector<PacketLayout> packets;
  MissionConstants constants;

  // The layout of an APID, or null when the mission does not know it.
  const PacketLayout* find(std::uint16_t apid) const;
  std::optional<std::size_t> unit_index(const std::string& name) const;
  // The units whose quaternions are A and B of the dual-unit sample.
  std::string unit_a() const;
  std::string unit_b() const;
};

// Loads and validates a dictionary. Errors read "FILE: path.to.field: what is wrong".
Result<MissionDictionary> load_mission(const std::string& path);
Result<MissionDictionary> parse_mission(const std::string& json_text, const std::string& name);

// The dictionary a command uses without --mission: the file $STARACC_MISSION names,
// else the PuJiang-1 dictionary compiled into the binary (so that it runs from any
// directory and after installation, with no path to the source tree).
Result<MissionDictionary> default_mission();
// The file at `path` when it is not empty, else default_mission().
Result<MissionDictionary> load_mission_or_default(const std::string& path);
// The text of the compiled-in dictionary (schema/missions/pujiang1.json).
const std::string& builtin_mission_json();

}  // namespace staracc::mission
