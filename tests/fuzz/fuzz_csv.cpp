// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the two CSV readers (samples and dual), on the same input.

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "staracc/csv/samples_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  {
    std::istringstream in(text);
    (void)staracc::csv::read_samples(in, "fuzz.csv");
  }
  {
    std::istringstream in(text);
    (void)staracc::csv::read_dual(in, "fuzz.csv");
  }
  return 0;
}
