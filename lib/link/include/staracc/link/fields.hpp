// SPDX-License-Identifier: Apache-2.0
#pragma once
// A dictionary field's bits in a packet, read and written: bit spans numbered from the
// most significant bit (CCSDS), either byte order, two's complement of any length,
// IEEE floats, polynomial conversions, and the CUC, CDS and calendar time codes.
// Times come out as UTC unix seconds, whatever the code's scale.

#include <cstdint>

#include "staracc/mission/dictionary.hpp"

namespace staracc::link {

// The bits of `span` as an unsigned number, most significant first.
std::uint64_t read_bits(const std::uint8_t* packet, const mission::BitSpan& span);
// Writes the low `span.bits` bits of `raw` there, leaving the bits around it.
void write_bits(std::uint8_t* packet, const mission::BitSpan& span, std::uint64_t raw);

// The field's raw value as transmitted (byte order applied; not sign-extended): what
// status rules and enumerations compare.
std::uint64_t read_raw(const std::uint8_t* packet, const mission::Field& field);

// The field's value: converted number, or the time in UTC unix seconds.
double read_value(const std::uint8_t* packet, const mission::Field& field);

// A field prepared for the decoder's hot path: what read_value() gives, to the bit.
// Whole big-endian integers with at most a linear conversion and UTC CUC codes, most
// fields of most packets, are read byte by byte with their coefficients at hand; any
// other field goes through read_value(). The field must outlive the reader.
class FieldReader {
 public:
  explicit FieldReader(const mission::Field& field);
  double operator()(const std::uint8_t* packet) const;

 private:
  enum class Path : std::uint8_t { kGeneral, kWholeInteger, kUtcCuc };
  const mission::Field* field_;
  Path path_ = Path::kGeneral;
  double c0_ = 0, c1_ = 1;  // a whole integer's conversion, c0 + c1 raw
  double fine_unit_ = 1;    // a CUC code's fine-time step, 2^-(8 fine)
};

// The inverse, for the encoder: the raw value nearest to `value` (clamped to the
// field's range), or the time code of a UTC unix time.
void write_value(std::uint8_t* packet, const mission::Field& field, double value);

}  // namespace staracc::link
