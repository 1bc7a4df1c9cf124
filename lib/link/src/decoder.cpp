// SPDX-License-Identifier: Apache-2.0
#include "staracc/link/decoder.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>

#include "reed_solomon.hpp"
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

// A packet layout compiled for the hot path: the fields with a role, their readers and
// where their values go.
struct CompiledField {
  FieldReader read;
  std::size_t role;
};

struct CompiledLayout {
  const PacketLayout* layout = nullptr;
  std::vector<CompiledField> fields;
  bool carries_aux = false;  // an attitude packet with aux roles gives an aux sample too
};

// Whether a status rule holds for this packet.
bool holds(const PacketLayout& l, const StatusRule& rule, const std::uint8_t* packet) {
  if (rule.kind == StatusRule::Kind::kAlways) return true;
  return rule.holds(read_raw(packet, l.fields[rule.field]));
}

// One virtual channel's frame count and the packet being reassembled on it.
struct VirtualChannel {
  bool seen = false;
  std::uint32_t last_count = 0;
  std::vector<std::uint8_t> packet;  // bytes of a packet that runs on into the next frame
  bool in_packet = false;
  std::uint64_t packet_from = 0;  // stream offset of the CADU where that packet began
};

}  // namespace

struct Decoder::State {
  State(const MissionDictionary& m, SampleSink& s, WallClock clock)
      : mission(m), sink(s), now(std::move(clock)), cadu_length(4 + m.frames.codeblock_length()) {
    if (m.frames.randomized) pn = pseudo_random_sequence(m.frames.codeblock_length());
    by_apid.resize(2048);
    last_sequence.assign(2048, -1);
    for (const PacketLayout& p : m.packets) {
      CompiledLayout c;
      c.layout = &p;
      for (const Field& f : p.fields) {
        // The secondary header's time, when the sample has its own, is not read.
        if (!f.role || *f.role == Role::kHeaderTime) continue;
        c.fields.push_back({FieldReader(f), static_cast<std::size_t>(*f.role)});
        c.carries_aux =
            c.carries_aux || (p.kind == PacketKind::kAttitude && mission::is_aux_role(*f.role));
      }
      by_apid[p.apid] = std::move(c);
    }
    frame.resize(m.frames.codeblock_length());
  }

  const MissionDictionary& mission;
  SampleSink& sink;
  WallClock now;
  double latest_plausible = 0;  // now() + the margin, at the start of each push
  const std::size_t cadu_length;
  std::vector<std::uint8_t> pn;
  std::vector<CompiledLayout> by_apid;
  std::vector<int> last_sequence;  // per APID, -1 before its first packet
  LinkCounters counters;
  std::array<VirtualChannel, 64> vcs;

  std::vector<std::uint8_t> buffer;  // unconsumed stream bytes, at most about two CADUs
  bool locked = false;               // a marker is expected at the start of `buffer`
  std::vector<std::uint8_t> frame;   // the current codeblock, derandomised: the frame first
  std::uint64_t cadu_offset = 0;     // stream offset of the CADU being decoded

  // The stream offset of buffer[0].
  std::uint64_t buffer_offset() const { return counters.bytes - buffer.size(); }

  std::uint64_t resume_offset() const {
    std::uint64_t r = buffer_offset();
    for (const VirtualChannel& vc : vcs) {
      if (vc.in_packet) r = std::min(r, vc.packet_from);
    }
    return r;
  }

  // --- CADU sync (ICD §1) ------------------------------------------------------------

  static bool is_marker(const std::uint8_t* p) { return std::memcmp(p, kSyncMarker, 4) == 0; }

  // The first marker at or after `from` in buffer, or npos.
  std::size_t find_marker(std::size_t from) const {
    // In indices, not pointers: the buffer may be empty (data() null), and a pointer
    // four bytes past a null one is undefined even unread (UBSan says so).
    const std::uint8_t* begin = buffer.data();
    for (std::size_t at = from; at + 4 <= buffer.size();) {
      const auto* p = static_cast<const std::uint8_t*>(
          std::memchr(begin + at, kSyncMarker[0], buffer.size() - at));
      if (p == nullptr) break;
      at = static_cast<std::size_t>(p - begin);
      if (at + 4 > buffer.size()) break;
      if (is_marker(p)) return at;
      ++at;
    }
    return std::string::npos;
  }

  void push(std::span<const std::uint8_t> bytes) {
    counters.bytes += bytes.size();
    buffer.insert(buffer.end(), bytes.begin(), bytes.end());
    if (mission.input == mission::Input::kPackets) {
      push_packets();
      return;
    }
    std::size_t pos = 0;
    for (;;) {
      if (!locked) {
        const std::size_t m = find_marker(pos);
        if (m == std::string::npos) {
          // Keep the last three bytes: they may be the start of a marker.
          const std::size_t keep_from = buffer.size() >= 3 ? std::max(pos, buffer.size() - 3) : pos;
          counters.garbage_bytes += keep_from - pos;
          pos = keep_from;
          break;
        }
        counters.garbage_bytes += m - pos;
        pos = m;
        locked = true;
      }
      if (buffer.size() - pos < cadu_length) break;  // wait for the rest of the CADU
      if (!is_marker(&buffer[pos])) {
        ++counters.sync_losses;  // anything but a marker where one was expected
        locked = false;
        continue;
      }
      const std::uint8_t* f = &buffer[pos + 4];
      if (pn.empty()) {
        std::memcpy(frame.data(), f, frame.size());
      } else {
        for (std::size_t i = 0; i < frame.size(); ++i) frame[i] = f[i] ^ pn[i];
      }
      if (const Check c = check_codeblock(); c != Check::kGood) {
        // A CADU cut short holds the next marker: search again from just after this
        // marker so that the next CADU is not lost with it.
        const std::size_t next = find_marker(pos + 1);
        if (next != std::string::npos && next < pos + cadu_length) {
          ++counters.truncated_cadus;
          pos = next;
        } else {
          ++(c == Check::kUncorrectable ? counters.rs_uncorrectable : counters.crc_errors);
          pos += cadu_length;
        }
        continue;
      }
      ++counters.cadus;
      cadu_offset = buffer_offset() + pos;
      on_frame();
      pos += cadu_length;
    }
    buffer.erase(buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(pos));
  }

  enum class Check : std::uint8_t { kGood, kUncorrectable, kCrc };

  // Reed-Solomon first (CCSDS 131.0-B: the frame is what the code protects), then the
  // frame's own CRC where it has one.
  Check check_codeblock() {
    const mission::FrameSettings& fs = mission.frames;
    if (fs.rs_interleave > 0) {
      const RsResult r = rs_correct(frame.data(), fs.rs_interleave, fs.rs_virtual_fill);
      if (!r.ok) return Check::kUncorrectable;
      ++counters.rs_codeblocks;
      counters.rs_corrected_symbols += static_cast<std::uint64_t>(r.corrected);
    }
    const std::size_t n = fs.frame_length;
    if (fs.fecf && frame_crc({frame.data(), n - 2}) != read_u16(&frame[n - 2])) return Check::kCrc;
    return Check::kGood;
  }

  // --- Level-0 packets, back to back with no frames ----------------------------------

  void push_packets() {
    std::size_t pos = 0;
    while (buffer.size() - pos >= kPacketHeaderLength) {
      // Version 0 is the only space packet there is: anything else is not a header,
      // and the search for one goes on a byte further.
      if ((buffer[pos] >> 5) != 0) {
        ++counters.bad_packet_headers;
        ++pos;
        continue;
      }
      const std::size_t total = kPacketHeaderLength + read_u16(&buffer[pos + 4]) + 1;
      if (buffer.size() - pos < total) break;  // wait for the rest of the packet
      on_packet({buffer.data() + pos, total});
      pos += total;
    }
    buffer.erase(buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(pos));
  }

  void finish() {
    if (mission.input == mission::Input::kPackets) {
      if (!buffer.empty()) ++counters.truncated_packets;  // the last packet was cut short
      buffer.clear();
      return;
    }
    // Bytes after a marker that never became a whole CADU: the last CADU was cut short.
    if (locked && !buffer.empty()) {
      if (buffer.size() >= 4 && is_marker(buffer.data())) {
        ++counters.truncated_cadus;
      } else {
        counters.garbage_bytes += buffer.size();
      }
    } else {
      counters.garbage_bytes += buffer.size();
    }
    buffer.clear();
    locked = false;
  }

  // --- TM transfer frame (CCSDS 132.0-B-3, ICD §2) -----------------------------------

  // What a frame's primary header says, TM or AOS alike.
  struct FrameHeader {
    bool good = false;
    unsigned scid = 0, vcid = 0;
    std::uint32_t count = 0, count_modulus = 256;
    std::uint16_t fhp = 0;
    std::size_t data_offset = 0, data_length = 0;
  };

  // TM (CCSDS 132.0-B-3, ICD §2): version 0, 10-bit spacecraft id, 3-bit VC, 8-bit
  // VC count, the first header pointer in the data field status.
  FrameHeader tm_header() const {
    const std::uint8_t* h = frame.data();
    FrameHeader f;
    const bool ocf = (h[1] & 1u) != 0;
    const bool secondary_header = (h[4] & 0x80u) != 0;
    f.good = (h[0] >> 6) == 0 && !secondary_header;
    f.scid = ((h[0] & 0x3Fu) << 4) | (h[1] >> 4);
    f.vcid = (h[1] >> 1) & 0x7u;
    f.count = h[3];
    f.fhp = static_cast<std::uint16_t>(((h[4] & 0x7u) << 8) | h[5]);
    f.data_offset = kFrameHeaderLength;
    f.data_length = mission.frames.frame_length - kFrameHeaderLength - (ocf ? 4 : 0) -
                    (mission.frames.fecf ? 2 : 0);
    return f;
  }

  // AOS (CCSDS 732.0-B): version 1 (binary 01), 8-bit spacecraft id, 6-bit VC, 24-bit
  // VC count, a signalling octet; the insert zone; the M_PDU header's first header
  // pointer; then the packet zone, the OCF and FECF where the dictionary has them.
  FrameHeader aos_header() const {
    const mission::FrameSettings& fs = mission.frames;
    const std::uint8_t* h = frame.data();
    FrameHeader f;
    f.good = (h[0] >> 6) == 1;
    f.scid = ((h[0] & 0x3Fu) << 2) | (h[1] >> 6);
    f.vcid = h[1] & 0x3Fu;
    f.count = (std::uint32_t{h[2]} << 16) | (std::uint32_t{h[3]} << 8) | h[4];
    f.count_modulus = 1u << 24;
    const std::uint8_t* mpdu = h + kFrameHeaderLength + fs.insert_zone;
    f.fhp = static_cast<std::uint16_t>(((mpdu[0] & 0x7u) << 8) | mpdu[1]);
    f.data_offset = kFrameHeaderLength + fs.insert_zone + 2;
    f.data_length = fs.frame_length - f.data_offset - (fs.ocf ? 4 : 0) - (fs.fecf ? 2 : 0);
    return f;
  }

  void on_frame() {
    const FrameHeader fh =
        mission.frames.type == mission::FrameType::kAos ? aos_header() : tm_header();
    if (mission.frames.spacecraft_id && fh.scid != *mission.frames.spacecraft_id) {
      ++counters.wrong_spacecraft;
      return;
    }
    if (!fh.good) {
      ++counters.bad_frame_header;
      return;
    }
    const std::uint16_t fhp = fh.fhp;
    if (fh.vcid == mission.frames.idle_vc || fhp == kFhpIdleData) {
      ++counters.idle_frames;
      return;
    }
    ++counters.frames;
    VcCounters& vcc = counters.vc[fh.vcid];
    ++vcc.frames;
    VirtualChannel& vc = vcs[fh.vcid];
    const std::uint32_t expected = (vc.last_count + 1) % fh.count_modulus;
    if (vc.seen && fh.count != expected) {
      // Frames were lost: the packet being reassembled is broken (ICD §2).
      ++vcc.gaps;
      vcc.frames_lost += (fh.count + fh.count_modulus - expected) % fh.count_modulus;
      if (vc.in_packet) {
        ++vcc.packets_broken;
        vc.in_packet = false;
        vc.packet.clear();
      }
    }
    vc.seen = true;
    vc.last_count = fh.count;

    const std::size_t data_length = fh.data_length;
    const std::span<const std::uint8_t> data(frame.data() + fh.data_offset, data_length);
    if (fhp == kFhpNoPacketStart) {
      if (vc.in_packet) continue_packet(vc, data, /*must_end=*/false);
      return;
    }
    if (fhp >= data_length) {
      ++counters.bad_frame_header;  // a pointer past the data field
      vc.in_packet = false;
      vc.packet.clear();
      return;
    }
    if (vc.in_packet) continue_packet(vc, data.first(fhp), /*must_end=*/true);
    // New packets start at the first header pointer and run back to back.
    std::size_t pos = fhp;
    while (pos < data_length) {
      const std::size_t left = data_length - pos;
      if (left < kPacketHeaderLength) {
        start_partial(vc, data.subspan(pos));
        return;
      }
      const std::size_t total = kPacketHeaderLength + read_u16(&data[pos + 4]) + 1;
      if (total > left) {
        start_partial(vc, data.subspan(pos));
        return;
      }
      on_packet(data.subspan(pos, total));
      pos += total;
    }
  }

  void start_partial(VirtualChannel& vc, std::span<const std::uint8_t> bytes) {
    vc.packet.assign(bytes.begin(), bytes.end());
    vc.in_packet = true;
    vc.packet_from = cadu_offset;
  }

  // Appends the bytes that continue the packet in reassembly. With `must_end`, the
  // packet must end exactly at the end of `bytes` (the first header pointer).
  void continue_packet(VirtualChannel& vc, std::span<const std::uint8_t> bytes, bool must_end) {
    std::size_t used = 0;
    if (vc.packet.size() < kPacketHeaderLength) {
      const std::size_t take = std::min(bytes.size(), kPacketHeaderLength - vc.packet.size());
      vc.packet.insert(vc.packet.end(), bytes.begin(),
                       bytes.begin() + static_cast<std::ptrdiff_t>(take));
      used = take;
      if (vc.packet.size() < kPacketHeaderLength) {
        if (must_end) fail_reassembly(vc);
        return;
      }
    }
    const std::size_t total = kPacketHeaderLength + read_u16(&vc.packet[4]) + 1;
    const std::size_t need = total - vc.packet.size();
    const std::size_t avail = bytes.size() - used;
    if (avail < need) {
      if (must_end) {
        fail_reassembly(vc);
        return;
      }
      vc.packet.insert(vc.packet.end(), bytes.begin() + static_cast<std::ptrdiff_t>(used),
                       bytes.end());
      return;
    }
    if (must_end && avail != need) {
      fail_reassembly(vc);
      return;
    }
    vc.packet.insert(vc.packet.end(), bytes.begin() + static_cast<std::ptrdiff_t>(used),
                     bytes.begin() + static_cast<std::ptrdiff_t>(used + need));
    on_packet(vc.packet);
    vc.packet.clear();
    vc.in_packet = false;
    // Bytes after a completed packet in a frame with no packet start are fill; a
    // frame that says a packet starts at its pointer is handled by the caller.
  }

  void fail_reassembly(VirtualChannel& vc) {
    ++counters.reassembly_errors;
    vc.packet.clear();
    vc.in_packet = false;
  }

  // --- Space packet (CCSDS 133.0-B-2, ICD §3–4) ---------------------------------------

  void on_packet(std::span<const std::uint8_t> p) {
    const auto apid = static_cast<std::uint16_t>(((p[0] & 0x7u) << 8) | p[1]);
    if (apid == kIdleApid) {
      ++counters.idle_packets;
      return;
    }
    ++counters.packets_by_apid[apid];
    count_sequence(apid, read_u16(&p[2]) & 0x3FFFu);
    const CompiledLayout& c = by_apid[apid];
    if (c.layout == nullptr) {
      ++counters.unknown_apid;
      return;
    }
    const bool has_secondary = ((p[0] >> 3) & 1u) != 0;
    if (p.size() != c.layout->length || (c.layout->secondary_header && !has_secondary)) {
      ++counters.bad_length;
      return;
    }
    ++counters.packets;
    std::array<double, kRoleCount> v{};
    std::array<bool, kRoleCount> have{};
    for (const CompiledField& f : c.fields) {
      v[f.role] = f.read(p.data());
      have[f.role] = true;
    }
    if (have[static_cast<std::size_t>(Role::kTime)] && !plausible(at(v, Role::kTime))) return;
    emit(*c.layout, p.data(), v, have);
    if (c.carries_aux) emit_aux(*c.layout, v, have);
  }

  // Whether the mission can have sent a sample of this time
  // (mission::MissionConstants::launch_unix); one it cannot is counted. A NaN is none.
  bool plausible(double t) {
    if (t > latest_plausible) {
      ++counters.in_future;
      return false;
    }
    if (!(t >= mission.constants.launch_unix.value_or(-1e300))) {
      ++counters.before_launch;
      return false;
    }
    return true;
  }

  // A jump in an APID's 14-bit sequence count: packets lost before this one.
  void count_sequence(std::uint16_t apid, unsigned sequence) {
    const int last = last_sequence[apid];
    last_sequence[apid] = static_cast<int>(sequence);
    if (last < 0) return;
    const unsigned expected = (static_cast<unsigned>(last) + 1) & 0x3FFFu;
    if (sequence == expected) return;
    ++counters.sequence_gaps;
    ++counters.sequence_gaps_by_apid[apid];
    counters.packets_missing += (sequence - expected) & 0x3FFFu;
  }

  static double at(const std::array<double, kRoleCount>& v, Role r) {
    return v[static_cast<std::size_t>(r)];
  }

  void emit_aux(const PacketLayout& layout, const std::array<double, kRoleCount>& v,
                const std::array<bool, kRoleCount>& have) {
    using R = Role;
    telemetry::AuxSample s;
    s.time = at(v, R::kTime);
    auto opt = [&](R r) {
      return have[static_cast<std::size_t>(r)] ? std::optional<double>(at(v, r)) : std::nullopt;
    };
    if (have[static_cast<std::size_t>(R::kDetected)] && have[static_cast<std::size_t>(R::kGuide)] &&
        have[static_cast<std::size_t>(R::kAttitudeStars)]) {
      s.stars = telemetry::StarCounts{static_cast<int>(at(v, R::kDetected)),
                                      static_cast<int>(at(v, R::kGuide)),
                                      static_cast<int>(at(v, R::kAttitudeStars))};
    }
    s.mount_temp_c = opt(R::kMountTempC);
    s.detector_temp_c = opt(R::kDetectorTempC);
    s.gray_dn = opt(R::kGrayDn);
    s.integration_ms = opt(R::kIntegrationMs);
    ++counters.aux_samples;
    sink.aux(layout.unit, s);
  }

  void emit(const PacketLayout& layout, const std::uint8_t* packet,
            const std::array<double, kRoleCount>& v, const std::array<bool, kRoleCount>& have) {
    using R = Role;
    switch (layout.kind) {
      case PacketKind::kAttitude: {
        telemetry::AttitudeSample s;
        s.time = at(v, R::kTime);
        s.q = {at(v, R::kQScalar), at(v, R::kQX), at(v, R::kQY), at(v, R::kQZ)};
        s.valid = holds(layout, layout.valid, packet);
        s.mode = static_cast<std::uint8_t>(at(v, R::kMode));
        ++counters.attitude_samples;
        sink.attitude(layout.unit, s);
        break;
      }
      case PacketKind::kOrbitAngles: {
        telemetry::OrbitAngles s{at(v, R::kTime), at(v, R::kRollDeg), at(v, R::kPitchDeg),
                                 at(v, R::kYawDeg), holds(layout, layout.valid, packet)};
        ++counters.orbit_angle_samples;
        sink.orbit_angles(layout.unit, s);
        break;
      }
      case PacketKind::kAux:
        emit_aux(layout, v, have);
        break;
      case PacketKind::kDual: {
        telemetry::DualSample s;
        s.time = at(v, R::kTime);
        s.orbit = static_cast<std::uint32_t>(at(v, R::kOrbit));
        s.arg_lat_deg = at(v, R::kArgLatDeg);
        s.time_a = at(v, R::kTimeA);
        s.q_a = {at(v, R::kQaScalar), at(v, R::kQaX), at(v, R::kQaY), at(v, R::kQaZ)};
        s.valid_a = holds(layout, layout.valid_a, packet);
        s.time_b = at(v, R::kTimeB);
        s.q_b = {at(v, R::kQbScalar), at(v, R::kQbX), at(v, R::kQbY), at(v, R::kQbZ)};
        s.valid_b = holds(layout, layout.valid_b, packet);
        ++counters.dual_samples;
        sink.dual(s);
        break;
      }
    }
  }
};

double system_clock_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

Decoder::Decoder(const MissionDictionary& mission, SampleSink& sink, WallClock now)
    : state_(std::make_unique<State>(mission, sink, std::move(now))) {}
Decoder::~Decoder() = default;
void Decoder::push(std::span<const std::uint8_t> bytes) {
  state_->latest_plausible = state_->now() + state_->mission.constants.future_margin_s;
  state_->push(bytes);
}
void Decoder::finish() { state_->finish(); }
const LinkCounters& Decoder::counters() const { return state_->counters; }
std::uint64_t Decoder::resume_offset() const { return state_->resume_offset(); }

}  // namespace staracc::link
