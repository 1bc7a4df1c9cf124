// SPDX-License-Identifier: Apache-2.0
#include "staracc/link/ccsds.hpp"

#include <boost/crc.hpp>

namespace staracc::link {

std::uint16_t frame_crc(std::span<const std::uint8_t> bytes) {
  boost::crc_optimal<16, 0x1021, 0xFFFF, 0, false, false> crc;
  crc.process_bytes(bytes.data(), bytes.size());
  return crc.checksum();
}

std::vector<std::uint8_t> pseudo_random_sequence(std::size_t length) {
  // Fibonacci LFSR of CCSDS 131.0-B: the output is the register's low bit, the
  // feedback (taps of x^8 + x^7 + x^5 + x^3 + 1) enters at the top. Checked against
  // the ICD's first bytes FF 48 0E C0 9A 0D 70 BC in the tests.
  std::vector<std::uint8_t> out(length);
  std::uint8_t reg = 0xFF;
  for (std::size_t i = 0; i < length; ++i) {
    std::uint8_t byte = 0;
    for (int b = 0; b < 8; ++b) {
      byte = static_cast<std::uint8_t>((byte << 1) | (reg & 1));
      const auto feedback =
          static_cast<std::uint8_t>((reg ^ (reg >> 3) ^ (reg >> 5) ^ (reg >> 7)) & 1);
      reg = static_cast<std::uint8_t>((reg >> 1) | (feedback << 7));
    }
    out[i] = byte;
  }
  return out;
}

}  // namespace staracc::link
