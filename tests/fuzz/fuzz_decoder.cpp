// libFuzzer target: the incremental CADU decoder, fed the input in chunks whose sizes
// the input's own first bytes choose (a TCP stream splits anywhere). Plain and
// randomised frames. Checks that counters only grow and resume_offset stays behind
// what was pushed.

#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "discard_sink.hpp"
#include "staracc/link/decoder.hpp"

namespace {

const staracc::mission::MissionDictionary& mission(bool randomized) {
  static const staracc::mission::MissionDictionary plain = [] {
    auto m = staracc::mission::default_mission();
    if (!m) std::abort();
    return m.value();
  }();
  static const staracc::mission::MissionDictionary random = [] {
    auto m = plain;
    m.frames.randomized = true;
    return m;
  }();
  return randomized ? random : plain;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  staracc::fuzz::DiscardSink sink;
  staracc::link::Decoder d(mission((data[0] & 1) != 0), sink);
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
