// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the mission dictionary loader. Any text is a dictionary or an
// error message, never a crash; an accepted one builds a decoder.

#include <cstddef>
#include <cstdint>
#include <string>

#include "discard_sink.hpp"
#include "staracc/link/decoder.hpp"
#include "staracc/mission/dictionary.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto m = staracc::mission::parse_mission(text, "fuzz.json");
  if (m) {
    staracc::fuzz::DiscardSink sink;
    staracc::link::Decoder d(m.value(), sink);
    d.push({data, size});
    d.finish();
  }
  return 0;
}
