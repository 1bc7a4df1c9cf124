// SPDX-License-Identifier: Apache-2.0
#pragma once
// The dictionary's names for its enums, one table each (core/enum_names.hpp): what the
// parser reads and its messages print.

#include "staracc/core/enum_names.hpp"
#include "staracc/mission/dictionary.hpp"

namespace staracc::mission::parse {

// In the order of Role's enumerators.
inline constexpr EnumNames<Role, kRoleCount> kRoleNames{{
    "time",
    "header_time",
    "q_scalar",
    "q_x",
    "q_y",
    "q_z",
    "mode",
    "roll_deg",
    "pitch_deg",
    "yaw_deg",
    "gray_dn",
    "detected",
    "guide",
    "attitude_stars",
    "mount_temp_c",
    "detector_temp_c",
    "integration_ms",
    "orbit",
    "arg_lat_deg",
    "time_a",
    "qa_scalar",
    "qa_x",
    "qa_y",
    "qa_z",
    "time_b",
    "qb_scalar",
    "qb_x",
    "qb_y",
    "qb_z",
}};
inline constexpr EnumNames<Encoding, 6> kEncodingNames{
    {"uint", "int", "float", "cuc", "cds", "calendar"}};
inline constexpr EnumNames<PacketKind, 4> kPacketKindNames{
    {"attitude", "orbit_angles", "aux", "dual"}};
inline constexpr EnumNames<TimeScale, 3> kTimeScaleNames{{"utc", "tai", "gps"}};
inline constexpr EnumNames<Input, 2> kInputNames{{"cadu", "packets"}};
inline constexpr EnumNames<FrameType, 2> kFrameTypeNames{{"tm", "aos"}};

}  // namespace staracc::mission::parse
