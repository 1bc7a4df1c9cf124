// SPDX-License-Identifier: Apache-2.0
#pragma once
// The star tracker telemetry as plain values (no Eigen, no I/O): one definition of each
// sample, which the decoder, the encoder, the simulator, the store and the CSV reader
// produce and the accuracy methods read.

#include <cstdint>
#include <optional>

#include "staracc/attitude/quaternion.hpp"

namespace staracc::telemetry {

// Star tracker operating modes (ICD §4.1).
enum class Mode : std::uint8_t { kStandby = 0, kAcquisition = 1, kTracking = 2 };

// One 2 s attitude sample of one unit (ICD §4.1).
struct AttitudeSample {
  double time = 0;  // exposure mid-time, unix seconds
  attitude::Quaternion q;
  bool valid = false;
  std::uint8_t mode = 0;  // Mode as transmitted; other values are kept and not tracking
};

struct StarCounts {
  int detected = 0;
  int guide = 0;     // catalogue stars predicted in the field of view
  int attitude = 0;  // stars used in the attitude solution
};

// One 2 s auxiliary sample of one unit (ICD §4.4); each field may be absent (a CSV of
// ground tests need not carry it).
struct AuxSample {
  double time = 0;
  std::optional<StarCounts> stars;
  std::optional<double> mount_temp_c;
  std::optional<double> detector_temp_c;
  std::optional<double> gray_dn;
  std::optional<double> integration_ms;
};

// The spacecraft's roll, pitch and yaw in the orbit frame as one unit reports them
// (ICD §4.2).
struct OrbitAngles {
  double time = 0;
  double roll_deg = 0, pitch_deg = 0, yaw_deg = 0;
  bool valid = false;
};

// One 16 s OBC sample of both units taken together (ICD §4.3).
struct DualSample {
  double time = 0;  // OBC sampling time
  std::uint32_t orbit = 0;
  double arg_lat_deg = 0;
  double time_a = 0;  // unit A exposure mid-time
  attitude::Quaternion q_a;
  bool valid_a = false;
  double time_b = 0;
  attitude::Quaternion q_b;
  bool valid_b = false;
};

}  // namespace staracc::telemetry
