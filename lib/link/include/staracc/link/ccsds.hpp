// SPDX-License-Identifier: Apache-2.0
#pragma once
// The CCSDS pieces shared by the decoder and the encoder: the attached sync marker,
// the frame error control CRC and the pseudo-randomiser. Field values and time codes
// are in fields.hpp.

#include <cstdint>
#include <span>
#include <vector>

namespace staracc::link {

// Attached sync marker of CCSDS 131.0-B (ICD §1).
inline constexpr std::uint8_t kSyncMarker[4] = {0x1A, 0xCF, 0xFC, 0x1D};

inline constexpr std::size_t kFrameHeaderLength = 6;   // CCSDS 132.0-B-3 primary header
inline constexpr std::size_t kPacketHeaderLength = 6;  // CCSDS 133.0-B-2 primary header
inline constexpr std::size_t kCucLength = 6;           // the secondary header, CUC(4,2)
inline constexpr std::uint16_t kFhpNoPacketStart = 0x7FF;
inline constexpr std::uint16_t kFhpIdleData = 0x7FE;
inline constexpr std::uint16_t kIdleApid = 0x7FF;

// CRC-16-CCITT: polynomial 0x1021, initial value 0xFFFF, no reflection, no final XOR
// (CCSDS 132.0-B-3 §4.1.6; ICD §2). Boost.CRC's table-driven implementation.
std::uint16_t frame_crc(std::span<const std::uint8_t> bytes);

// The CCSDS 131.0-B pseudo-random sequence, h(x) = x^8 + x^7 + x^5 + x^3 + 1, all
// ones at the start of each frame: FF 48 0E C0 9A 0D 70 BC ... for `length` bytes.
std::vector<std::uint8_t> pseudo_random_sequence(std::size_t length);

inline std::uint16_t read_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>((p[0] << 8) | p[1]);
}
inline void write_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 8);
  p[1] = static_cast<std::uint8_t>(v);
}

}  // namespace staracc::link
