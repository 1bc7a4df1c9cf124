#include "staracc/link/encoder.hpp"

#include <algorithm>
#include <cmath>

#include "staracc/core/ensure.hpp"
#include "staracc/link/ccsds.hpp"

namespace staracc::link {

// The dictionary's types, read on every line below.
using mission::Field;
using mission::FieldType;
using mission::kRoleCount;
using mission::MissionDictionary;
using mission::PacketKind;
using mission::PacketLayout;
using mission::Role;
namespace {

void put(std::uint8_t* b, const Field& f, double value, double epoch) {
  if (f.type == FieldType::kCuc42) {
    write_cuc(b, value, epoch);
    return;
  }
  // NaN to an integer is undefined behaviour: a value that has none is sent as 0.
  double raw = std::round(value / f.scale);
  if (std::isnan(raw)) raw = 0;
  auto clamp = [&](double lo, double hi) {
    return static_cast<std::int64_t>(std::clamp(raw, lo, hi));
  };
  switch (f.type) {
    case FieldType::kU8:
      b[0] = static_cast<std::uint8_t>(clamp(0, 255));
      break;
    case FieldType::kU16:
      write_u16(b, static_cast<std::uint16_t>(clamp(0, 65535)));
      break;
    case FieldType::kU32:
      write_u32(b, static_cast<std::uint32_t>(clamp(0, 4294967295.0)));
      break;
    case FieldType::kI16:
      write_u16(b, static_cast<std::uint16_t>(static_cast<std::int16_t>(clamp(-32768, 32767))));
      break;
    case FieldType::kI32:
      write_u32(b, static_cast<std::uint32_t>(
                       static_cast<std::int32_t>(clamp(-2147483648.0, 2147483647.0))));
      break;
    case FieldType::kCuc42:
      break;
  }
}

void set(std::array<double, kRoleCount>& v, Role r, double x) {
  v[static_cast<std::size_t>(r)] = x;
}

}  // namespace

PacketEncoder::PacketEncoder(const MissionDictionary& mission) : mission_(mission) {}

const PacketLayout& PacketEncoder::layout(PacketKind kind, std::size_t unit) const {
  for (const PacketLayout& p : mission_.packets) {
    if (p.kind == kind && (kind == PacketKind::kDual || p.unit == unit)) return p;
  }
  STARACC_ENSURE(false, "the mission has no packet of this kind for this unit");
  return mission_.packets.front();
}

std::vector<std::uint8_t> PacketEncoder::header(std::uint16_t apid, double time,
                                                std::size_t user_data_length) {
  std::vector<std::uint8_t> p(kPacketHeaderLength + kCucLength + user_data_length, 0);
  // Version 0, telemetry, secondary header present, the APID; unsegmented, a count.
  p[0] = static_cast<std::uint8_t>(0x08 | ((apid >> 8) & 0x7));
  p[1] = static_cast<std::uint8_t>(apid);
  const std::uint16_t seq = sequence_[apid]++ & 0x3FFF;
  write_u16(&p[2], static_cast<std::uint16_t>(0xC000 | seq));
  write_u16(&p[4], static_cast<std::uint16_t>(kCucLength + user_data_length - 1));
  write_cuc(&p[kPacketHeaderLength], time, mission_.time_epoch_unix);
  return p;
}

std::vector<std::uint8_t> PacketEncoder::build(const PacketLayout& l, double time,
                                               const std::array<double, kRoleCount>& v) {
  std::vector<std::uint8_t> p = header(l.apid, time, l.user_data_length);
  std::uint8_t* user = p.data() + kPacketHeaderLength + kCucLength;
  for (const Field& f : l.fields) {
    put(user + f.offset, f, v[static_cast<std::size_t>(f.role)], mission_.time_epoch_unix);
  }
  return p;
}

std::vector<std::uint8_t> PacketEncoder::attitude(std::size_t unit,
                                                  const telemetry::AttitudeSample& s) {
  std::array<double, kRoleCount> v{};
  set(v, Role::kTime, s.time);
  set(v, Role::kQ0, s.q.q0);
  set(v, Role::kQ1, s.q.q1);
  set(v, Role::kQ2, s.q.q2);
  set(v, Role::kQ3, s.q.q3);
  set(v, Role::kValid, s.valid ? 1 : 0);
  set(v, Role::kMode, s.mode);
  return build(layout(PacketKind::kAttitude, unit), s.time, v);
}

std::vector<std::uint8_t> PacketEncoder::aux(std::size_t unit, const telemetry::AuxSample& s) {
  std::array<double, kRoleCount> v{};
  set(v, Role::kTime, s.time);
  if (s.stars) {
    set(v, Role::kDetected, s.stars->detected);
    set(v, Role::kGuide, s.stars->guide);
    set(v, Role::kAttitudeStars, s.stars->attitude);
  }
  set(v, Role::kMountTempC, s.mount_temp_c.value_or(0));
  set(v, Role::kDetectorTempC, s.detector_temp_c.value_or(0));
  set(v, Role::kGrayDn, s.gray_dn.value_or(0));
  set(v, Role::kIntegrationMs, s.integration_ms.value_or(0));
  return build(layout(PacketKind::kAux, unit), s.time, v);
}

std::vector<std::uint8_t> PacketEncoder::orbit_angles(std::size_t unit,
                                                      const telemetry::OrbitAngles& s) {
  std::array<double, kRoleCount> v{};
  set(v, Role::kTime, s.time);
  set(v, Role::kRollDeg, s.roll_deg);
  set(v, Role::kPitchDeg, s.pitch_deg);
  set(v, Role::kYawDeg, s.yaw_deg);
  set(v, Role::kValid, s.valid ? 1 : 0);
  return build(layout(PacketKind::kOrbitAngles, unit), s.time, v);
}

std::vector<std::uint8_t> PacketEncoder::dual(const telemetry::DualSample& s) {
  std::array<double, kRoleCount> v{};
  set(v, Role::kTime, s.time);
  set(v, Role::kOrbit, s.orbit);
  set(v, Role::kArgLatDeg, s.arg_lat_deg);
  set(v, Role::kTimeA, s.time_a);
  set(v, Role::kQa0, s.q_a.q0);
  set(v, Role::kQa1, s.q_a.q1);
  set(v, Role::kQa2, s.q_a.q2);
  set(v, Role::kQa3, s.q_a.q3);
  set(v, Role::kValidA, s.valid_a ? 1 : 0);
  set(v, Role::kTimeB, s.time_b);
  set(v, Role::kQb0, s.q_b.q0);
  set(v, Role::kQb1, s.q_b.q1);
  set(v, Role::kQb2, s.q_b.q2);
  set(v, Role::kQb3, s.q_b.q3);
  set(v, Role::kValidB, s.valid_b ? 1 : 0);
  return build(layout(PacketKind::kDual, 0), s.time, v);
}

std::vector<std::uint8_t> PacketEncoder::other(std::uint16_t apid, double time, std::size_t n) {
  std::vector<std::uint8_t> p = header(apid, time, n);
  for (std::size_t i = 0; i < n; ++i)
    p[kPacketHeaderLength + kCucLength + i] = static_cast<std::uint8_t>(i * 7);
  return p;
}

FrameEncoder::FrameEncoder(const MissionDictionary& mission, CaduSink sink)
    : mission_(mission),
      sink_(std::move(sink)),
      data_length_(mission.frame_length - kFrameHeaderLength - 2) {
  if (mission.randomized) pn_ = pseudo_random_sequence(mission.frame_length);
}

void FrameEncoder::add(std::uint8_t vc, std::span<const std::uint8_t> packet) {
  OpenFrame& f = open_[vc];
  std::size_t pos = 0;
  if (f.fhp == kFhpNoPacketStart && f.data.size() < data_length_) {
    f.fhp = static_cast<std::uint16_t>(f.data.size());  // the first packet to start here
  }
  while (pos < packet.size()) {
    const std::size_t take = std::min(packet.size() - pos, data_length_ - f.data.size());
    f.data.insert(f.data.end(), packet.begin() + static_cast<std::ptrdiff_t>(pos),
                  packet.begin() + static_cast<std::ptrdiff_t>(pos + take));
    pos += take;
    if (f.data.size() == data_length_) {
      send(vc, mission_.spacecraft_id, f.data, f.fhp, f.count++);
      f.data.clear();
      f.fhp = kFhpNoPacketStart;  // the packet runs on: no packet starts in the next frame yet
    }
  }
}

void FrameEncoder::flush(std::uint8_t vc) {
  OpenFrame& f = open_[vc];
  if (f.data.empty()) return;
  // The smallest idle packet is 7 bytes; a smaller gap takes an idle packet that runs
  // through one more frame.
  const std::size_t gap = data_length_ - f.data.size();
  const std::size_t idle = gap >= 7 ? gap : gap + data_length_;
  std::vector<std::uint8_t> p(idle, 0x55);
  p[0] = 0x07;
  p[1] = 0xFF;
  write_u16(&p[2], 0xC000);
  write_u16(&p[4], static_cast<std::uint16_t>(idle - kPacketHeaderLength - 1));
  add(vc, p);
}

void FrameEncoder::idle_frame() {
  const std::vector<std::uint8_t> data(data_length_, 0x55);
  send(mission_.idle_vc, mission_.spacecraft_id, data, kFhpIdleData,
       open_[mission_.idle_vc].count++);
}

void FrameEncoder::foreign_frame(std::uint16_t spacecraft_id) {
  const std::vector<std::uint8_t> data(data_length_, 0xAA);
  send(1, spacecraft_id, data, 0, 0);
}

void FrameEncoder::send(std::uint8_t vc, std::uint16_t scid, std::span<const std::uint8_t> data,
                        std::uint16_t fhp, std::uint8_t vc_count) {
  std::vector<std::uint8_t> cadu(4 + mission_.frame_length, 0);
  std::copy(std::begin(kSyncMarker), std::end(kSyncMarker), cadu.begin());
  std::uint8_t* h = cadu.data() + 4;
  h[0] = static_cast<std::uint8_t>((scid >> 4) & 0x3F);  // version 0
  h[1] = static_cast<std::uint8_t>(((scid & 0xF) << 4) | ((vc & 7) << 1));
  h[2] = master_count_++;
  h[3] = vc_count;
  // No secondary header, sync flag 0, packet order 0, segment length id 0b11.
  h[4] = static_cast<std::uint8_t>(0x18 | ((fhp >> 8) & 0x7));
  h[5] = static_cast<std::uint8_t>(fhp);
  std::copy(data.begin(), data.end(), h + kFrameHeaderLength);
  const std::size_t n = mission_.frame_length;
  write_u16(h + n - 2, frame_crc({h, n - 2}));
  if (!pn_.empty()) {
    for (std::size_t i = 0; i < n; ++i) h[i] ^= pn_[i];
  }
  sink_(cadu);
}

}  // namespace staracc::link
