// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the incremental decoder, fed the input in chunks whose sizes the
// input's own first bytes choose (a TCP stream splits anywhere). The first byte also
// chooses the link: plain or randomised TM frames, level-0 packets, the NST's bit
// fields and calendar times, or AOS frames with Reed-Solomon. Checks that counters
// only grow and resume_offset stays behind what was pushed.

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "discard_sink.hpp"
#include "staracc/link/decoder.hpp"

namespace {

using staracc::mission::MissionDictionary;

MissionDictionary pujiang1() {
  auto m = staracc::mission::default_mission();
  if (!m) std::abort();
  return m.value();
}

const MissionDictionary& mission(unsigned which) {
  static const std::array<MissionDictionary, 5> missions = [] {
    std::array<MissionDictionary, 5> a{pujiang1(), pujiang1(), pujiang1(), {}, pujiang1()};
    a[1].frames.randomized = true;
    a[2].input = staracc::mission::Input::kPackets;
    auto nst = staracc::mission::load_mission(STARACC_SCHEMA_DIR "/cygnss-nst.json");
    if (!nst) std::abort();
    a[3] = nst.value();
    staracc::mission::FrameSettings& f = a[4].frames;
    f.type = staracc::mission::FrameType::kAos;
    f.spacecraft_id = 165;
    f.idle_vc = 63;
    f.frame_length = 892;
    f.fecf = false;
    f.randomized = true;
    f.rs_interleave = 4;
    return a;
  }();
  return missions[which % missions.size()];
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  staracc::fuzz::DiscardSink sink;
  staracc::link::Decoder d(mission(data[0]), sink);
  const std::size_t step = 1 + data[1] * 17u;  // 1 to 4336 bytes a push
  std::size_t pushed = 0;
  for (std::size_t i = 2; i < size; i += step) {
    const std::size_t n = std::min(step, size - i);
    d.push({data + i, n});
    pushed += n;
    if (d.resume_offset() > pushed || d.counters().bytes != pushed) std::abort();
  }
  d.finish();
  return 0;
}
