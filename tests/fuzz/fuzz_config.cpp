// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the daemon's config file, alert rules included.

#include <cstddef>
#include <cstdint>
#include <string>

#include "staracc/daemon/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)staracc::daemon::parse_config(std::string(reinterpret_cast<const char*>(data), size),
                                      "fuzz.json");
  return 0;
}
