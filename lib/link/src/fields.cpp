// SPDX-License-Identifier: Apache-2.0
#include "staracc/link/fields.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "staracc/core/time.hpp"

namespace staracc::link {
namespace {

using mission::BitSpan;
using mission::ByteOrder;
using mission::Encoding;
using mission::Field;
using mission::TimeScale;

// Days from the CDS epoch, 1958-01-01, to 1970-01-01.
constexpr std::int64_t kCdsEpochDays = 4383;

double to_utc(double t, TimeScale scale) {
  switch (scale) {
    case TimeScale::kUtc:
      return t;
    case TimeScale::kTai:
      return utc_from_tai(t);
    case TimeScale::kGps:
      return utc_from_tai(t + kTaiMinusGps);
  }
  return t;
}

double from_utc(double utc, TimeScale scale) {
  switch (scale) {
    case TimeScale::kUtc:
      return utc;
    case TimeScale::kTai:
      return tai_from_utc(utc);
    case TimeScale::kGps:
      return tai_from_utc(utc) - kTaiMinusGps;
  }
  return utc;
}

BitSpan sub(std::size_t byte, unsigned bits) { return BitSpan{byte, 0, bits}; }

double poly_value(const std::vector<double>& poly, double x) {
  if (poly.empty()) return x;
  // A scale alone is one product, as the raw × scale it stands for.
  if (poly.size() == 2 && poly[0] == 0) return poly[1] * x;
  double v = 0;
  for (std::size_t i = poly.size(); i-- > 0;) v = v * x + poly[i];
  return v;
}

// The raw number whose conversion is `value`: exact for a linear conversion, by
// Newton's method for a higher polynomial.
double poly_inverse(const std::vector<double>& poly, double value) {
  if (poly.empty()) return value;
  if (poly.size() == 1) return 0;
  double x = (value - poly[0]) / poly[1];
  if (poly.size() == 2) return x;
  for (int i = 0; i < 50; ++i) {
    double f = 0, df = 0;
    for (std::size_t k = poly.size(); k-- > 0;) {
      df = df * x + f;
      f = f * x + poly[k];
    }
    if (df == 0) break;
    const double step = (f - value) / df;
    x -= step;
    if (std::fabs(step) < 1e-12 * (1 + std::fabs(x))) break;
  }
  return x;
}

// The number the raw bits stand for, before conversion.
double number_of(std::uint64_t raw, const Field& f) {
  switch (f.encoding) {
    case Encoding::kSigned: {
      const unsigned n = f.at.bits;
      if (n < 64 && ((raw >> (n - 1)) & 1u) != 0) raw |= ~std::uint64_t{0} << n;
      return static_cast<double>(static_cast<std::int64_t>(raw));
    }
    case Encoding::kFloat:
      return f.at.bits == 32
                 ? static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>(raw)))
                 : std::bit_cast<double>(raw);
    default:
      return static_cast<double>(raw);
  }
}

double cuc_time(const std::uint8_t* p, const Field& f) {
  const auto coarse = static_cast<double>(read_bits(p, sub(f.at.byte, 8 * f.cuc.coarse)));
  double fine = 0;
  if (f.cuc.fine > 0) {
    fine = static_cast<double>(read_bits(p, sub(f.at.byte + f.cuc.coarse, 8 * f.cuc.fine))) /
           std::ldexp(1.0, static_cast<int>(8 * f.cuc.fine));
  }
  return f.cuc.epoch_unix + coarse + fine;
}

double cds_time(const std::uint8_t* p, const Field& f) {
  const std::size_t day_bytes = f.cds.day_bits / 8;
  const auto day = static_cast<std::int64_t>(read_bits(p, sub(f.at.byte, f.cds.day_bits)));
  const auto ms = static_cast<double>(read_bits(p, sub(f.at.byte + day_bytes, 32)));
  const double us = f.cds.microseconds
                        ? static_cast<double>(read_bits(p, sub(f.at.byte + day_bytes + 4, 16)))
                        : 0;
  return static_cast<double>(day - kCdsEpochDays) * 86400.0 + ms / 1e3 + us / 1e6;
}

double calendar_time(const std::uint8_t* p, const Field& f) {
  const mission::CalendarCode& c = f.calendar;
  const auto year = static_cast<std::int64_t>(read_bits(p, c.year));
  const auto doy = static_cast<std::int64_t>(read_bits(p, c.day_of_year));
  const auto seconds = static_cast<double>(read_bits(p, c.hour) * 3600 +
                                           read_bits(p, c.minute) * 60 + read_bits(p, c.second));
  const double us = c.microsecond ? static_cast<double>(read_bits(p, *c.microsecond)) : 0;
  const std::int64_t days = days_from_civil(year, 1, 1) + doy - c.first_day;
  return static_cast<double>(days) * 86400.0 + seconds + us / 1e6;
}

void write_cuc(std::uint8_t* p, const Field& f, double t) {
  const double since = std::max(0.0, t - f.cuc.epoch_unix);
  const auto ticks = static_cast<std::uint64_t>(
      std::llround(since * std::ldexp(1.0, static_cast<int>(8 * f.cuc.fine))));
  write_bits(p, sub(f.at.byte, 8 * f.cuc.coarse), ticks >> (8 * f.cuc.fine));
  if (f.cuc.fine > 0) write_bits(p, sub(f.at.byte + f.cuc.coarse, 8 * f.cuc.fine), ticks);
}

void write_cds(std::uint8_t* p, const Field& f, double t) {
  const std::int64_t per_day = f.cds.microseconds ? 86'400'000'000 : 86'400'000;
  const std::int64_t ticks = std::llround(t * (f.cds.microseconds ? 1e6 : 1e3));
  std::int64_t day = ticks / per_day, of_day = ticks % per_day;
  if (of_day < 0) {
    of_day += per_day;
    --day;
  }
  const std::size_t day_bytes = f.cds.day_bits / 8;
  write_bits(p, sub(f.at.byte, f.cds.day_bits), static_cast<std::uint64_t>(day + kCdsEpochDays));
  const std::int64_t ms = f.cds.microseconds ? of_day / 1000 : of_day;
  write_bits(p, sub(f.at.byte + day_bytes, 32), static_cast<std::uint64_t>(ms));
  if (f.cds.microseconds)
    write_bits(p, sub(f.at.byte + day_bytes + 4, 16), static_cast<std::uint64_t>(of_day % 1000));
}

void write_calendar(std::uint8_t* p, const Field& f, double t) {
  const mission::CalendarCode& c = f.calendar;
  const std::int64_t us_total = std::llround(t * 1e6);
  std::int64_t days = us_total / 86'400'000'000, of_day = us_total % 86'400'000'000;
  if (of_day < 0) {
    of_day += 86'400'000'000;
    --days;
  }
  std::int64_t year = 0;
  unsigned month = 0, day = 0;
  civil_from_days(days, year, month, day);
  const std::int64_t doy = days - days_from_civil(year, 1, 1) + c.first_day;
  const std::int64_t s = of_day / 1'000'000;
  write_bits(p, c.year, static_cast<std::uint64_t>(year));
  write_bits(p, c.day_of_year, static_cast<std::uint64_t>(doy));
  write_bits(p, c.hour, static_cast<std::uint64_t>(s / 3600));
  write_bits(p, c.minute, static_cast<std::uint64_t>(s / 60 % 60));
  write_bits(p, c.second, static_cast<std::uint64_t>(s % 60));
  if (c.microsecond) write_bits(p, *c.microsecond, static_cast<std::uint64_t>(of_day % 1'000'000));
}

// The raw bits of a number field, in the field's byte order.
void write_raw(std::uint8_t* p, const Field& f, std::uint64_t raw) {
  if (f.order == ByteOrder::kBig) {
    write_bits(p, f.at, raw);
    return;
  }
  for (std::size_t i = 0; i < f.at.bits / 8; ++i) {
    p[f.at.byte + i] = static_cast<std::uint8_t>(raw >> (8 * i));
  }
}

}  // namespace

std::uint64_t read_bits(const std::uint8_t* p, const BitSpan& s) {
  std::uint64_t out = 0;
  if (s.bit == 0 && s.bits % 8 == 0) {
    for (std::size_t i = 0; i < s.bits / 8; ++i) out = (out << 8) | p[s.byte + i];
    return out;
  }
  std::size_t pos = s.byte * 8 + s.bit;
  for (unsigned left = s.bits; left > 0;) {
    const unsigned offset = pos % 8, avail = 8 - offset, take = std::min(avail, left);
    const unsigned chunk =
        (static_cast<unsigned>(p[pos / 8]) >> (avail - take)) & ((1u << take) - 1u);
    out = (out << take) | chunk;
    left -= take;
    pos += take;
  }
  return out;
}

void write_bits(std::uint8_t* p, const BitSpan& s, std::uint64_t raw) {
  // From the least significant end: the span's last bit is raw's bit 0.
  std::size_t end = s.byte * 8 + s.bit + s.bits;  // one past the last bit
  for (unsigned left = s.bits; left > 0;) {
    const std::size_t last = end - 1;
    const unsigned in_byte = static_cast<unsigned>(last % 8);  // 0 = MSB
    const unsigned room = in_byte + 1, take = std::min(room, left);
    const unsigned shift = 7 - in_byte;
    const unsigned mask = ((1u << take) - 1u) << shift;
    std::uint8_t& b = p[last / 8];
    b = static_cast<std::uint8_t>((b & ~mask) | ((static_cast<unsigned>(raw) << shift) & mask));
    raw = take >= 64 ? 0 : raw >> take;
    left -= take;
    end -= take;
  }
}

std::uint64_t read_raw(const std::uint8_t* p, const Field& f) {
  if (f.order == ByteOrder::kBig) return read_bits(p, f.at);
  std::uint64_t out = 0;
  for (std::size_t i = f.at.bits / 8; i > 0; --i) out = (out << 8) | p[f.at.byte + i - 1];
  return out;
}

double read_value(const std::uint8_t* p, const Field& f) {
  switch (f.encoding) {
    case Encoding::kCuc:
      return to_utc(cuc_time(p, f), f.scale);
    case Encoding::kCds:
      return to_utc(cds_time(p, f), f.scale);
    case Encoding::kCalendar:
      return to_utc(calendar_time(p, f), f.scale);
    default:
      return poly_value(f.poly, number_of(read_raw(p, f), f));
  }
}

FieldReader::FieldReader(const Field& f) : field_(&f) {
  const bool integer = f.encoding == Encoding::kUnsigned || f.encoding == Encoding::kSigned;
  if (integer && f.order == ByteOrder::kBig && f.at.bit == 0 && f.at.bits % 8 == 0 &&
      f.poly.size() <= 2) {
    path_ = Path::kWholeInteger;
    if (f.poly.size() == 2) {
      c0_ = f.poly[0];
      c1_ = f.poly[1];
    } else if (f.poly.size() == 1) {
      c0_ = f.poly[0];
      c1_ = 0;
    }
  } else if (f.encoding == Encoding::kCuc && f.scale == TimeScale::kUtc) {
    path_ = Path::kUtcCuc;
    fine_unit_ = std::ldexp(1.0, -8 * static_cast<int>(f.cuc.fine));
  }
}

double FieldReader::operator()(const std::uint8_t* packet) const {
  const Field& f = *field_;
  const std::uint8_t* b = packet + f.at.byte;
  switch (path_) {
    case Path::kWholeInteger: {
      std::uint64_t raw = 0;
      for (unsigned i = 0; i < f.at.bits / 8; ++i) raw = (raw << 8) | b[i];
      const double x = number_of(raw, f);
      // As poly_value() computes it: c1 x alone when c0 is 0.
      return c0_ == 0 ? c1_ * x : c0_ + c1_ * x;
    }
    case Path::kUtcCuc: {
      std::uint64_t coarse = 0, fine = 0;
      for (unsigned i = 0; i < f.cuc.coarse; ++i) coarse = (coarse << 8) | *b++;
      for (unsigned i = 0; i < f.cuc.fine; ++i) fine = (fine << 8) | *b++;
      // fine × 2^-8n is fine / 2^8n exactly, as cuc_time() divides.
      return f.cuc.epoch_unix + static_cast<double>(coarse) +
             static_cast<double>(fine) * fine_unit_;
    }
    case Path::kGeneral:
      break;
  }
  return read_value(packet, f);
}

void write_value(std::uint8_t* p, const Field& f, double value) {
  switch (f.encoding) {
    case Encoding::kCuc:
      write_cuc(p, f, from_utc(value, f.scale));
      return;
    case Encoding::kCds:
      write_cds(p, f, from_utc(value, f.scale));
      return;
    case Encoding::kCalendar:
      write_calendar(p, f, from_utc(value, f.scale));
      return;
    case Encoding::kFloat: {
      const double x = poly_inverse(f.poly, value);
      write_raw(p, f,
                f.at.bits == 32 ? std::bit_cast<std::uint32_t>(static_cast<float>(x))
                                : std::bit_cast<std::uint64_t>(x));
      return;
    }
    case Encoding::kUnsigned:
    case Encoding::kSigned: {
      // NaN to an integer is undefined behaviour: a value that has none is sent as 0.
      double raw = std::round(poly_inverse(f.poly, value));
      if (std::isnan(raw)) raw = 0;
      const unsigned n = f.at.bits;
      const bool is_signed = f.encoding == Encoding::kSigned;
      const double hi = is_signed ? std::ldexp(1.0, static_cast<int>(n) - 1) - 1
                                  : std::ldexp(1.0, static_cast<int>(n)) - 1;
      const double lo = is_signed ? -std::ldexp(1.0, static_cast<int>(n) - 1) : 0.0;
      raw = std::clamp(raw, lo, hi);
      // 2^63 − 1 and 2^64 − 1 round up in a double: clamp in integers at the top.
      std::uint64_t bits = 0;
      if (is_signed) {
        bits = raw >= 9.2233720368547748e18
                   ? std::numeric_limits<std::int64_t>::max()
                   : static_cast<std::uint64_t>(static_cast<std::int64_t>(raw));
      } else {
        bits = raw >= 1.8446744073709552e19 ? std::numeric_limits<std::uint64_t>::max()
                                            : static_cast<std::uint64_t>(raw);
      }
      if (n < 64) bits &= (std::uint64_t{1} << n) - 1;
      write_raw(p, f, bits);
      return;
    }
  }
}

}  // namespace staracc::link
