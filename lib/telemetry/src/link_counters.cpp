// SPDX-License-Identifier: Apache-2.0
#include "staracc/telemetry/link_counters.hpp"

#include <utility>

namespace staracc::telemetry {
namespace {

// Applies `op` to every counter of a with the same counter of o: one list of the
// fields for adding and subtracting counters.
template <class Op>
void combine(LinkCounters& a, const LinkCounters& o, Op op) {
  for (auto [x, y] : {std::pair{&a.bytes, &o.bytes},
                      {&a.cadus, &o.cadus},
                      {&a.sync_losses, &o.sync_losses},
                      {&a.garbage_bytes, &o.garbage_bytes},
                      {&a.truncated_cadus, &o.truncated_cadus},
                      {&a.crc_errors, &o.crc_errors},
                      {&a.rs_codeblocks, &o.rs_codeblocks},
                      {&a.rs_corrected_symbols, &o.rs_corrected_symbols},
                      {&a.rs_uncorrectable, &o.rs_uncorrectable},
                      {&a.wrong_spacecraft, &o.wrong_spacecraft},
                      {&a.bad_frame_header, &o.bad_frame_header},
                      {&a.idle_frames, &o.idle_frames},
                      {&a.frames, &o.frames},
                      {&a.packets, &o.packets},
                      {&a.idle_packets, &o.idle_packets},
                      {&a.unknown_apid, &o.unknown_apid},
                      {&a.bad_length, &o.bad_length},
                      {&a.reassembly_errors, &o.reassembly_errors},
                      {&a.sequence_gaps, &o.sequence_gaps},
                      {&a.packets_missing, &o.packets_missing},
                      {&a.bad_packet_headers, &o.bad_packet_headers},
                      {&a.truncated_packets, &o.truncated_packets},
                      {&a.before_launch, &o.before_launch},
                      {&a.in_future, &o.in_future},
                      {&a.attitude_samples, &o.attitude_samples},
                      {&a.aux_samples, &o.aux_samples},
                      {&a.orbit_angle_samples, &o.orbit_angle_samples},
                      {&a.dual_samples, &o.dual_samples}}) {
    *x = op(*x, *y);
  }
  for (std::size_t v = 0; v < a.vc.size(); ++v) {
    a.vc[v].frames = op(a.vc[v].frames, o.vc[v].frames);
    a.vc[v].gaps = op(a.vc[v].gaps, o.vc[v].gaps);
    a.vc[v].frames_lost = op(a.vc[v].frames_lost, o.vc[v].frames_lost);
    a.vc[v].packets_broken = op(a.vc[v].packets_broken, o.vc[v].packets_broken);
  }
  for (std::size_t i = 0; i < a.packets_by_apid.size(); ++i) {
    a.packets_by_apid[i] = op(a.packets_by_apid[i], o.packets_by_apid[i]);
    a.sequence_gaps_by_apid[i] = op(a.sequence_gaps_by_apid[i], o.sequence_gaps_by_apid[i]);
  }
}

}  // namespace

LinkCounters& LinkCounters::operator+=(const LinkCounters& o) {
  combine(*this, o, [](std::uint64_t x, std::uint64_t y) { return x + y; });
  return *this;
}

LinkCounters& LinkCounters::operator-=(const LinkCounters& o) {
  combine(*this, o, [](std::uint64_t x, std::uint64_t y) { return x - y; });
  return *this;
}

}  // namespace staracc::telemetry
