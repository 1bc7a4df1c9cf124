// SPDX-License-Identifier: Apache-2.0
#include "staracc/link/encoder.hpp"

#include <algorithm>
#include <cmath>

#include "reed_solomon.hpp"
#include "staracc/core/ensure.hpp"
#include "staracc/link/ccsds.hpp"
#include "staracc/link/fields.hpp"

namespace staracc::link {

// The dictionary's types, read on every line below.
using mission::Field;
using mission::kRoleCount;
using mission::MissionDictionary;
using mission::PacketKind;
using mission::PacketLayout;
using mission::Role;
using mission::StatusRule;
namespace {

void set(std::array<double, kRoleCount>& v, Role r, double x) {
  v[static_cast<std::size_t>(r)] = x;
}

// A raw value for which the rule holds, or fails, as `wanted`.
std::uint64_t raw_for(const StatusRule& rule, bool wanted) {
  switch (rule.kind) {
    case StatusRule::Kind::kAlways:
      return 0;
    case StatusRule::Kind::kEquals:
      return wanted ? rule.values.front() : (rule.values.front() == 0 ? 1 : 0);
    case StatusRule::Kind::kMask:
      // Flip the lowest bit under the mask to break the equality.
      return wanted ? rule.values.front() : rule.values.front() ^ (rule.mask & (~rule.mask + 1));
    case StatusRule::Kind::kIn: {
      if (wanted) return rule.values.front();
      std::uint64_t x = 0;
      while (rule.holds(x)) ++x;
      return x;
    }
  }
  return 0;
}

}  // namespace

PacketEncoder::PacketEncoder(const MissionDictionary& mission) : mission_(mission) {}

const PacketLayout& PacketEncoder::layout(PacketKind kind, std::size_t unit) const {
  const PacketLayout* p = mission_.packet_of(kind, unit);
  STARACC_ENSURE(p != nullptr, "the mission has no packet of this kind for this unit");
  return *p;
}

std::vector<std::uint8_t> PacketEncoder::header(std::uint16_t apid, std::size_t length,
                                                bool secondary_header) {
  std::vector<std::uint8_t> p(length, 0);
  // Version 0, telemetry, the secondary header flag, the APID; unsegmented, a count.
  p[0] = static_cast<std::uint8_t>((secondary_header ? 0x08 : 0x00) | ((apid >> 8) & 0x7));
  p[1] = static_cast<std::uint8_t>(apid);
  const std::uint16_t seq = sequence_[apid]++ & 0x3FFF;
  write_u16(&p[2], static_cast<std::uint16_t>(0xC000 | seq));
  write_u16(&p[4], static_cast<std::uint16_t>(length - kPacketHeaderLength - 1));
  return p;
}

std::vector<std::uint8_t> PacketEncoder::build(const PacketLayout& l, double time,
                                               const std::array<double, kRoleCount>& v,
                                               const Status& status) {
  std::vector<std::uint8_t> p = header(l.apid, l.length, l.secondary_header);
  for (const Field& f : l.fields) {
    if (!f.role) continue;
    // The secondary header's time is the sample's, as the ICD's packets carry it.
    const double x = *f.role == Role::kHeaderTime ? time : v[static_cast<std::size_t>(*f.role)];
    write_value(p.data(), f, x);
  }
  // The status fields: a raw value that makes each rule say what the sample says. A
  // mode field is a role, written above; its tracking rule reads it as it is.
  auto put_rule = [&](const StatusRule& rule, bool wanted) {
    if (rule.kind == StatusRule::Kind::kAlways) return;
    const Field& f = l.fields[rule.field];
    if (f.role) return;
    write_bits(p.data(), f.at, raw_for(rule, wanted));
  };
  put_rule(l.valid, status.valid);
  put_rule(l.valid_a, status.valid_a);
  put_rule(l.valid_b, status.valid_b);
  return p;
}

std::vector<std::uint8_t> PacketEncoder::attitude(std::size_t unit,
                                                  const telemetry::AttitudeSample& s) {
  std::array<double, kRoleCount> v{};
  set(v, Role::kTime, s.time);
  set(v, Role::kQScalar, s.q.q0);
  set(v, Role::kQX, s.q.q1);
  set(v, Role::kQY, s.q.q2);
  set(v, Role::kQZ, s.q.q3);
  set(v, Role::kMode, s.mode);
  return build(layout(PacketKind::kAttitude, unit), s.time, v, {s.valid, false, false});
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
  return build(layout(PacketKind::kAux, unit), s.time, v, {});
}

std::vector<std::uint8_t> PacketEncoder::orbit_angles(std::size_t unit,
                                                      const telemetry::OrbitAngles& s) {
  std::array<double, kRoleCount> v{};
  set(v, Role::kTime, s.time);
  set(v, Role::kRollDeg, s.roll_deg);
  set(v, Role::kPitchDeg, s.pitch_deg);
  set(v, Role::kYawDeg, s.yaw_deg);
  return build(layout(PacketKind::kOrbitAngles, unit), s.time, v, {s.valid, false, false});
}

std::vector<std::uint8_t> PacketEncoder::dual(const telemetry::DualSample& s) {
  std::array<double, kRoleCount> v{};
  set(v, Role::kTime, s.time);
  set(v, Role::kOrbit, s.orbit);
  set(v, Role::kArgLatDeg, s.arg_lat_deg);
  set(v, Role::kTimeA, s.time_a);
  set(v, Role::kQaScalar, s.q_a.q0);
  set(v, Role::kQaX, s.q_a.q1);
  set(v, Role::kQaY, s.q_a.q2);
  set(v, Role::kQaZ, s.q_a.q3);
  set(v, Role::kTimeB, s.time_b);
  set(v, Role::kQbScalar, s.q_b.q0);
  set(v, Role::kQbX, s.q_b.q1);
  set(v, Role::kQbY, s.q_b.q2);
  set(v, Role::kQbZ, s.q_b.q3);
  return build(layout(PacketKind::kDual, 0), s.time, v, {false, s.valid_a, s.valid_b});
}

std::vector<std::uint8_t> PacketEncoder::other(std::uint16_t apid, double time, std::size_t n) {
  // Another subsystem's packet as the ICD lays every packet out: a CUC(4,2) secondary
  // header from 2000-01-01, then the user data.
  mission::Field generated;
  generated.encoding = mission::Encoding::kCuc;
  generated.cuc = {4, 2, 946684800.0};
  generated.at = {kPacketHeaderLength, 0, 8 * kCucLength};
  std::vector<std::uint8_t> p = header(apid, kPacketHeaderLength + kCucLength + n, true);
  write_value(p.data(), generated, time);
  for (std::size_t i = 0; i < n; ++i)
    p[kPacketHeaderLength + kCucLength + i] = static_cast<std::uint8_t>(i * 7);
  return p;
}

FrameEncoder::FrameEncoder(const MissionDictionary& mission, CaduSink sink)
    : mission_(mission), sink_(std::move(sink)) {
  const mission::FrameSettings& fs = mission.frames;
  data_length_ = fs.type == mission::FrameType::kAos
                     ? fs.frame_length - kFrameHeaderLength - fs.insert_zone - 2 -
                           (fs.ocf ? 4 : 0) - (fs.fecf ? 2 : 0)
                     : fs.frame_length - kFrameHeaderLength - (fs.fecf ? 2 : 0);
  if (fs.randomized) pn_ = pseudo_random_sequence(fs.codeblock_length());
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
      send(vc, mission_.frames.spacecraft_id.value_or(0), f.data, f.fhp, f.count++);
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
  send(mission_.frames.idle_vc, mission_.frames.spacecraft_id.value_or(0), data, kFhpIdleData,
       open_[mission_.frames.idle_vc].count++);
}

void FrameEncoder::foreign_frame(std::uint16_t spacecraft_id) {
  const std::vector<std::uint8_t> data(data_length_, 0xAA);
  send(1, spacecraft_id, data, 0, 0);
}

void FrameEncoder::send(std::uint8_t vc, std::uint16_t scid, std::span<const std::uint8_t> data,
                        std::uint16_t fhp, std::uint32_t vc_count) {
  const mission::FrameSettings& fs = mission_.frames;
  std::vector<std::uint8_t> cadu(4 + fs.codeblock_length(), 0);
  std::copy(std::begin(kSyncMarker), std::end(kSyncMarker), cadu.begin());
  std::uint8_t* h = cadu.data() + 4;
  std::size_t data_at = kFrameHeaderLength;
  if (fs.type == mission::FrameType::kAos) {
    // Version 01, 8-bit spacecraft id, 6-bit VC, 24-bit VC count, signalling 0; the
    // insert zone (zeros); the M_PDU header with the first header pointer.
    h[0] = static_cast<std::uint8_t>(0x40 | ((scid >> 2) & 0x3F));
    h[1] = static_cast<std::uint8_t>(((scid & 0x3) << 6) | (vc & 0x3F));
    h[2] = static_cast<std::uint8_t>(vc_count >> 16);
    h[3] = static_cast<std::uint8_t>(vc_count >> 8);
    h[4] = static_cast<std::uint8_t>(vc_count);
    h[5] = 0;
    data_at += fs.insert_zone;
    write_u16(h + data_at, static_cast<std::uint16_t>(fhp & 0x7FF));
    data_at += 2;
  } else {
    h[0] = static_cast<std::uint8_t>((scid >> 4) & 0x3F);  // version 0
    h[1] = static_cast<std::uint8_t>(((scid & 0xF) << 4) | ((vc & 7) << 1));
    h[2] = master_count_++;
    h[3] = static_cast<std::uint8_t>(vc_count);
    // No secondary header, sync flag 0, packet order 0, segment length id 0b11.
    h[4] = static_cast<std::uint8_t>(0x18 | ((fhp >> 8) & 0x7));
    h[5] = static_cast<std::uint8_t>(fhp);
  }
  std::copy(data.begin(), data.end(), h + data_at);
  const std::size_t n = fs.frame_length;
  if (fs.fecf) write_u16(h + n - 2, frame_crc({h, n - 2}));
  if (fs.rs_interleave > 0) rs_encode(h, fs.rs_interleave, fs.rs_virtual_fill);
  if (!pn_.empty()) {
    for (std::size_t i = 0; i < pn_.size(); ++i) h[i] ^= pn_[i];
  }
  sink_(cadu);
}

}  // namespace staracc::link
