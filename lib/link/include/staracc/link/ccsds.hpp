#pragma once
// The CCSDS pieces shared by the decoder and the encoder: the attached sync marker,
// the frame error control CRC, the pseudo-randomiser and CUC time.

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
inline std::uint32_t read_u32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         p[3];
}
inline void write_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 8);
  p[1] = static_cast<std::uint8_t>(v);
}
inline void write_u32(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 24);
  p[1] = static_cast<std::uint8_t>(v >> 16);
  p[2] = static_cast<std::uint8_t>(v >> 8);
  p[3] = static_cast<std::uint8_t>(v);
}

// CUC(4,2): unix = epoch + coarse + fine / 65536 (ICD §3). Exact in a double.
inline double read_cuc(const std::uint8_t* p, double epoch_unix) {
  return epoch_unix + static_cast<double>(read_u32(p)) +
         static_cast<double>(read_u16(p + 4)) / 65536.0;
}
// The nearest CUC(4,2) code of a unix time at or after the epoch.
void write_cuc(std::uint8_t* p, double unix_time, double epoch_unix);

}  // namespace staracc::link
