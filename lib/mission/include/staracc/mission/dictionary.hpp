// SPDX-License-Identifier: Apache-2.0
#pragma once
// The mission dictionary: what a satellite's downlink looks like (level-0 packets or
// CADUs of TM frames, spacecraft id, randomisation) and where each value the engine
// needs sits in which packet, down to the bit. The decoder and the encoder are driven
// by it; another satellite is another JSON file, not another build. The PuJiang-1 file
// is schema/missions/pujiang1.json; docs/link.md "Writing a dictionary for your
// mission" explains every key. What the dictionary implies for the accuracy methods is
// in method_options.hpp, for the alert rules in alerts::default_alert_config.

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "staracc/core/result.hpp"

namespace staracc::mission {

// What a packet field means to the engine. Validity and tracking are not roles but
// rules over fields (StatusRule): a flag's meaning differs from one tracker to another.
enum class Role : std::uint8_t {
  kTime,
  kHeaderTime,  // the secondary header's time, when it is not the sample's: read, not used
  kQScalar,
  kQX,
  kQY,
  kQZ,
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
  kQaScalar,
  kQaX,
  kQaY,
  kQaZ,
  kTimeB,
  kQbScalar,
  kQbX,
  kQbY,
  kQbZ,  // dual-unit
  kCount
};
inline constexpr std::size_t kRoleCount = static_cast<std::size_t>(Role::kCount);

// The auxiliary roles (ICD §4.4): an aux packet's, or an attitude packet's when the
// tracker sends its status with its attitude.
inline constexpr std::array<Role, 7> kAuxRoles{
    Role::kGrayDn,     Role::kDetected,      Role::kGuide,        Role::kAttitudeStars,
    Role::kMountTempC, Role::kDetectorTempC, Role::kIntegrationMs};
constexpr bool is_aux_role(Role r) {
  for (Role a : kAuxRoles) {
    if (a == r) return true;
  }
  return false;
}

// How a field's bits are read.
enum class Encoding : std::uint8_t {
  kUnsigned,  // any length 1–64
  kSigned,    // two's complement, any length 2–64
  kFloat,     // IEEE 754, 32 or 64 bits
  kCuc,       // CCSDS unsegmented time code: coarse and fine octets
  kCds,       // CCSDS day segmented time code: day, ms of day, optional µs
  kCalendar   // year, day of year, hour, minute, second, µs in bit fields of their own
};

enum class ByteOrder : std::uint8_t { kBig, kLittle };

// The scale a time code counts in. The store keeps UTC (POSIX seconds, no leap
// seconds); TAI and GPS codes are converted with the leap-second table (core/time.hpp).
enum class TimeScale : std::uint8_t { kUtc, kTai, kGps };

// Where a field's bits are: bit 0 is the most significant bit of `byte`, which counts
// from the first byte of the packet (the primary header is bytes 0–5), as CCSDS, ITOS
// and CCSDSPy number them.
struct BitSpan {
  std::size_t byte = 0;
  unsigned bit = 0;
  unsigned bits = 8;
  std::size_t end_byte() const { return byte + (bit + bits + 7) / 8; }
};

struct CucCode {
  unsigned coarse = 4, fine = 2;  // octets
  double epoch_unix = 946684800;  // the epoch as a date in the code's time scale
};

struct CdsCode {
  unsigned day_bits = 16;  // 16 or 24
  bool microseconds = false;
};

// A time composed of calendar fields, e.g. Blue Canyon's NST. Days of the year count
// from `first_day` (1: 1 January is day 1).
struct CalendarCode {
  BitSpan year, day_of_year, hour, minute, second;
  std::optional<BitSpan> microsecond;
  int first_day = 1;
};

struct Field {
  std::string name;
  BitSpan at;  // not used by a calendar time: its parts have spans of their own
  Encoding encoding = Encoding::kUnsigned;
  ByteOrder order = ByteOrder::kBig;
  // value = Σ poly[i] · raw^i (CCSDSPy's and ITOS's "c0 c1 ..."); empty: the raw value.
  std::vector<double> poly;
  std::map<std::uint64_t, std::string> states;  // an enumeration's names, by raw value
  std::optional<Role> role;                     // none: read for a rule or kept for reference
  TimeScale scale = TimeScale::kUtc;            // time codes only
  CucCode cuc;
  CdsCode cds;
  CalendarCode calendar;

  bool is_time() const {
    return encoding == Encoding::kCuc || encoding == Encoding::kCds ||
           encoding == Encoding::kCalendar;
  }
};

// When a status holds, read from one field's raw value: always, equal to a value, one
// of a set, or equal to a value under a mask.
struct StatusRule {
  enum class Kind : std::uint8_t { kAlways, kEquals, kIn, kMask };
  Kind kind = Kind::kAlways;
  std::size_t field = 0;  // index into the packet's fields
  std::vector<std::uint64_t> values;
  std::uint64_t mask = ~std::uint64_t{0};

  bool holds(std::uint64_t raw) const {
    switch (kind) {
      case Kind::kAlways:
        return true;
      case Kind::kEquals:
      case Kind::kMask:
        return (raw & mask) == values.front();
      case Kind::kIn:
        for (std::uint64_t v : values) {
          if (raw == v) return true;
        }
        return false;
    }
    return false;
  }
};

enum class PacketKind : std::uint8_t { kAttitude, kOrbitAngles, kAux, kDual };

struct PacketLayout {
  std::uint16_t apid = 0;
  PacketKind kind = PacketKind::kAttitude;
  std::size_t unit = 0;    // index into MissionDictionary::units (not for kDual)
  std::size_t length = 0;  // the whole packet in bytes, primary header included
  bool secondary_header = true;
  std::vector<Field> fields;
  StatusRule valid;    // attitude and orbit angles: the sample is valid
  StatusRule valid_a;  // dual: unit A's, unit B's quaternion is valid
  StatusRule valid_b;
  StatusRule tracking;  // attitude: the unit is tracking (the mode field's rule)
};

// Which quaternion of the dual-unit sample (ICD §4.3) is a unit's: "A" or "B" in the
// dictionary; none for a unit outside the pair.
enum class PairRole : std::uint8_t { kNone, kA, kB };

struct UnitInfo {
  std::string name;
  PairRole role = PairRole::kNone;
  double integration_ms = 0;
  double period_s = 2.0;  // nominal sampling period (METHODS §1, §2 step 1)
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
  double nominal_sample_period_s = 2.0;  // a unit's period when it names none
  double dual_sample_period_s = 16.0;
  double window_s = 160;  // METHODS §3: the sliding window, W = window_s / period
  // METHODS §5 without dual-unit packets: the time of an ascending node, from which
  // orbits of orbit_period_s are counted (orbit 1 starts there).
  std::optional<double> node_unix;
  // Which sample times are plausible (a sample outside is counted and not stored): not
  // before the launch, where the dictionary gives it, and not more than
  // future_margin_s after the receiving computer's clock. A time outside is a wrong
  // epoch, a bit error that the CRC missed, or an on-board clock that was never set.
  std::optional<double> launch_unix;
  double future_margin_s = 86400;
  // An orbit is complete when each unit and the dual-unit samples have at least this
  // share of the samples their periods expect and no gap longer than this
  // (analysis::CoverageRules); else its figures are of part of an orbit, and say so.
  double coverage_min_share = 0.95;
  double coverage_max_gap_s = 600;
};

// What arrives on the link: CADUs of transfer frames, or level-0 packets back to back.
enum class Input : std::uint8_t { kCadu, kPackets };
// "cadu" or "packets", as link.input and `staracc ingest --input` name them.
std::optional<Input> parse_input(std::string_view name);

// TM transfer frames (CCSDS 132.0-B) or AOS transfer frames (CCSDS 732.0-B).
enum class FrameType : std::uint8_t { kTm, kAos };

struct FrameSettings {
  FrameType type = FrameType::kTm;
  std::size_t frame_length = 1024;             // the transfer frame, bytes, without the sync marker
  std::optional<std::uint16_t> spacecraft_id;  // needed to read CADUs
  bool randomized = false;
  std::uint8_t idle_vc = 7;     // AOS: 63
  bool fecf = true;             // the frame error control field (CRC-16) ends the frame
  std::size_t insert_zone = 0;  // AOS: bytes of insert zone after the header
  bool ocf = false;             // AOS: an operational control field before the FECF
  // Reed-Solomon (255,223) of CCSDS 131.0-B, dual basis: the interleave depth I (0:
  // none) and the virtual fill q, frame_length = (223 - q) I.
  unsigned rs_interleave = 0;
  unsigned rs_virtual_fill = 0;

  std::size_t codeblock_length() const {
    return rs_interleave == 0 ? frame_length : frame_length + 32 * std::size_t{rs_interleave};
  }
};

struct MissionDictionary {
  std::string mission;
  Input input = Input::kCadu;
  FrameSettings frames;
  std::vector<UnitInfo> units;
  std::vector<PacketLayout> packets;
  MissionConstants constants;
  std::string json;  // the text it was parsed from (the store keeps it for readers)

  // The layout of an APID, or null when the mission does not know it.
  const PacketLayout* find(std::uint16_t apid) const;
  // The packet of this kind for this unit (the dual one is of no unit), or null when
  // the mission has none.
  const PacketLayout* packet_of(PacketKind kind, std::size_t unit = 0) const;
  std::optional<std::size_t> unit_index(const std::string& name) const;
  // The pair: the units of roles A and B (the dual-unit sample's qa and qb where the
  // mission has that packet, METHODS §4); empty without.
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
// What --mission and the config's "mission" accept: a file's path, or the name of an
// installed dictionary (no '/' and no ".json": `cygnss-nst` is
// <data_dir>/missions/cygnss-nst.json, see core/data_dir.hpp); empty for
// default_mission().
Result<MissionDictionary> load_mission_or_default(const std::string& path_or_name);
// The dictionaries installed in <data_dir>/missions, by name, sorted.
std::vector<std::string> installed_missions();
// The text of the compiled-in dictionary (schema/missions/pujiang1.json).
const std::string& builtin_mission_json();

}  // namespace staracc::mission
