// SPDX-License-Identifier: Apache-2.0
// Every field type, bit layout, byte order and time code against bytes written by hand
// here, not only round trips through the encoder.

#include "staracc/link/fields.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "staracc/core/time.hpp"
#include "staracc/link/counters_json.hpp"

namespace staracc::link {
namespace {

using mission::BitSpan;
using mission::ByteOrder;
using mission::Encoding;
using mission::Field;
using mission::TimeScale;

Field number(Encoding e, std::size_t byte, unsigned bit, unsigned bits,
             ByteOrder order = ByteOrder::kBig, std::vector<double> poly = {}) {
  Field f;
  f.encoding = e;
  f.at = BitSpan{byte, bit, bits};
  f.order = order;
  f.poly = std::move(poly);
  return f;
}

double unix_of(const char* iso) { return parse_time(iso).value(); }

TEST(Fields, BitFieldsStartAnywhereAndCountFromTheMostSignificantBit) {
  // 0b1011'0110 0b0101'1100: bits 1..3 = 011, bits 5..11 = 1100101, bit 15 = 0.
  const std::vector<std::uint8_t> p = {0xB6, 0x5C};
  EXPECT_EQ(read_bits(p.data(), {0, 1, 3}), 0b011u);
  EXPECT_EQ(read_bits(p.data(), {0, 5, 7}), 0b1100101u);
  EXPECT_EQ(read_bits(p.data(), {1, 7, 1}), 0u);
  EXPECT_EQ(read_bits(p.data(), {0, 0, 16}), 0xB65Cu);
  // The NST's operating mode: 3 bits at byte 26, bit 1 (CYGNSS ENG_ADCSIO.csv).
  const std::vector<std::uint8_t> mode = {0x30};  // 0 011 0000
  EXPECT_EQ(read_bits(mode.data(), {0, 1, 3}), 3u);
}

TEST(Fields, WritingBitsLeavesTheBitsAroundThem) {
  std::vector<std::uint8_t> p = {0xFF, 0xFF, 0xFF};
  write_bits(p.data(), {0, 4, 9}, 0);  // bits 4..12
  EXPECT_EQ(p, (std::vector<std::uint8_t>{0xF0, 0x07, 0xFF}));
  write_bits(p.data(), {0, 4, 9}, 0x1A5);  // 1 1010 0101
  EXPECT_EQ(p, (std::vector<std::uint8_t>{0xFD, 0x2F, 0xFF}));
  EXPECT_EQ(read_bits(p.data(), {0, 4, 9}), 0x1A5u);
  std::vector<std::uint8_t> wide(9, 0);
  write_bits(wide.data(), {0, 3, 64}, 0x8000'0000'0000'0001ull);
  EXPECT_EQ(read_bits(wide.data(), {0, 3, 64}), 0x8000'0000'0000'0001ull);
  EXPECT_EQ(wide[0], 0x10);
  EXPECT_EQ(wide[8], 0x20);
}

TEST(Fields, SignedFieldsOfAnyLengthAreTwosComplement) {
  const std::vector<std::uint8_t> p = {0xFF, 0xFF, 0xFE, 0x80, 0x00, 0x00, 0x7F};
  EXPECT_EQ(read_value(p.data(), number(Encoding::kSigned, 0, 0, 24)), -2);  // int24
  EXPECT_EQ(read_value(p.data(), number(Encoding::kSigned, 3, 0, 24)), -8388608);
  EXPECT_EQ(read_value(p.data(), number(Encoding::kSigned, 6, 1, 7)), -1);  // 1111111
  EXPECT_EQ(read_value(p.data(), number(Encoding::kSigned, 6, 0, 8)), 127);
  EXPECT_EQ(read_value(p.data(), number(Encoding::kUnsigned, 0, 0, 24)), 16777214);
}

TEST(Fields, LittleEndianFieldsReadTheBytesBackwards) {
  const std::vector<std::uint8_t> p = {0x34, 0x12, 0xFE, 0xFF, 0xFF, 0xFF};
  EXPECT_EQ(read_value(p.data(), number(Encoding::kUnsigned, 0, 0, 16, ByteOrder::kLittle)),
            0x1234);
  EXPECT_EQ(read_value(p.data(), number(Encoding::kSigned, 2, 0, 32, ByteOrder::kLittle)), -2);
  std::vector<std::uint8_t> out(6, 0);
  write_value(out.data(), number(Encoding::kSigned, 2, 0, 32, ByteOrder::kLittle), -2);
  write_value(out.data(), number(Encoding::kUnsigned, 0, 0, 16, ByteOrder::kLittle), 0x1234);
  EXPECT_EQ(out, p);
}

TEST(Fields, FloatsAreIeee754InEitherByteOrder) {
  // 1.5f = 0x3FC00000; -2.25 = 0xC002000000000000.
  const std::vector<std::uint8_t> p = {0x3F, 0xC0, 0x00, 0x00, 0x00, 0x00, 0xC0, 0x3F,
                                       0xC0, 0x02, 0,    0,    0,    0,    0,    0};
  EXPECT_EQ(read_value(p.data(), number(Encoding::kFloat, 0, 0, 32)), 1.5);
  EXPECT_EQ(read_value(p.data(), number(Encoding::kFloat, 4, 0, 32, ByteOrder::kLittle)), 1.5);
  EXPECT_EQ(read_value(p.data(), number(Encoding::kFloat, 8, 0, 64)), -2.25);
  std::vector<std::uint8_t> out(16, 0);
  write_value(out.data(), number(Encoding::kFloat, 0, 0, 32), 1.5);
  write_value(out.data(), number(Encoding::kFloat, 4, 0, 32, ByteOrder::kLittle), 1.5);
  write_value(out.data(), number(Encoding::kFloat, 8, 0, 64), -2.25);
  EXPECT_EQ(out, p);
}

TEST(Fields, ConversionsArePolynomialsOfTheRawValue) {
  const std::vector<std::uint8_t> p = {0x00, 0x0A, 0xF6};  // 10, and int8 -10
  // The NST's detector temperature: X*0.8.
  EXPECT_DOUBLE_EQ(
      read_value(p.data(), number(Encoding::kSigned, 2, 0, 8, ByteOrder::kBig, {0, 0.8})), -8.0);
  // c0 + c1 x + c2 x²: 1 + 2·10 + 0.5·100.
  const Field quadratic = number(Encoding::kUnsigned, 0, 0, 16, ByteOrder::kBig, {1, 2, 0.5});
  EXPECT_DOUBLE_EQ(read_value(p.data(), quadratic), 71.0);
  std::vector<std::uint8_t> out(3, 0);
  write_value(out.data(), quadratic, 71.0);  // inverted by Newton's method
  EXPECT_EQ(out[1], 0x0A);
  // Out of range: clamped, not wrapped.
  write_value(out.data(), number(Encoding::kUnsigned, 0, 0, 8), 300);
  EXPECT_EQ(out[0], 0xFF);
  write_value(out.data(), number(Encoding::kSigned, 0, 0, 8), -300);
  EXPECT_EQ(out[0], 0x80);
}

Field time_code(Encoding e, TimeScale scale = TimeScale::kUtc) {
  Field f;
  f.encoding = e;
  f.scale = scale;
  return f;
}

TEST(Fields, CucTimesOfAnyLengthCountFromTheirEpoch) {
  // PuJiang-1's CUC(4,2) from 2000-01-01: 0x2C 0xE3 0x3F 0x00 coarse, 0x80 0x00 fine.
  Field cuc42 = time_code(Encoding::kCuc);
  cuc42.cuc = {4, 2, 946684800};
  cuc42.at = {0, 0, 48};
  const std::vector<std::uint8_t> p = {0x2C, 0xE3, 0x3F, 0x00, 0x80, 0x00};
  EXPECT_EQ(read_value(p.data(), cuc42), 946684800.0 + 0x2CE33F00 + 0.5);
  // CUC(2,1) from an epoch of 2020-01-01: 0x0100 s + 0x40/256 s.
  Field cuc21 = time_code(Encoding::kCuc);
  cuc21.cuc = {2, 1, unix_of("2020-01-01T00:00:00Z")};
  cuc21.at = {0, 0, 24};
  const std::vector<std::uint8_t> q = {0x01, 0x00, 0x40};
  EXPECT_EQ(read_value(q.data(), cuc21), unix_of("2020-01-01T00:04:16.25Z"));
  std::vector<std::uint8_t> out(6, 0);
  write_value(out.data(), cuc42, 946684800.0 + 0x2CE33F00 + 0.5);
  EXPECT_EQ(out, p);
}

TEST(Fields, CdsTimesCountDaysFrom1958) {
  // 2022-03-25 is day 23459 (0x5BA3) from 1958-01-01; 12:00:00.250 is 43,200,250 ms; 125 µs.
  Field cds = time_code(Encoding::kCds);
  cds.cds = {16, true};
  cds.at = {0, 0, 64};
  const std::vector<std::uint8_t> p = {0x5B, 0xA3, 0x02, 0x93, 0x2E, 0xFA, 0x00, 0x7D};
  EXPECT_DOUBLE_EQ(read_value(p.data(), cds), unix_of("2022-03-25T12:00:00.250125Z"));
  std::vector<std::uint8_t> out(8, 0);
  write_value(out.data(), cds, unix_of("2022-03-25T12:00:00.250125Z"));
  EXPECT_EQ(out, p);
  // A 24-bit day and no µs.
  Field cds24 = time_code(Encoding::kCds);
  cds24.cds = {24, false};
  cds24.at = {0, 0, 56};
  const std::vector<std::uint8_t> q = {0x00, 0x5B, 0xA3, 0x02, 0x93, 0x2E, 0xFA};
  EXPECT_DOUBLE_EQ(read_value(q.data(), cds24), unix_of("2022-03-25T12:00:00.250Z"));
}

TEST(Fields, TaiAndGpsTimesBecomeUtcThroughTheLeapSeconds) {
  // 37 s since 2017-01-01; 36 s in 2016; GPS = TAI - 19 s.
  EXPECT_EQ(tai_minus_utc(unix_of("2017-01-01T00:00:00Z")), 37);
  EXPECT_EQ(tai_minus_utc(unix_of("2016-12-31T23:59:59Z")), 36);
  EXPECT_EQ(tai_minus_utc(unix_of("1972-01-01T00:00:00Z")), 10);
  Field tai = time_code(Encoding::kCds, TimeScale::kTai);
  tai.cds = {16, false};
  tai.at = {0, 0, 48};
  // 2022-03-25T00:00:37.000 TAI is 2022-03-25T00:00:00Z.
  const std::vector<std::uint8_t> p = {0x5B, 0xA3, 0x00, 0x00, 0x90, 0x88};
  EXPECT_DOUBLE_EQ(read_value(p.data(), tai), unix_of("2022-03-25T00:00:00Z"));
  Field gps = tai;
  gps.scale = TimeScale::kGps;  // 37 - 19 = 18 s ahead of UTC
  EXPECT_DOUBLE_EQ(read_value(p.data(), gps), unix_of("2022-03-25T00:00:19Z"));
  std::vector<std::uint8_t> out(6, 0);
  write_value(out.data(), tai, unix_of("2022-03-25T00:00:00Z"));
  EXPECT_EQ(out, p);
}

TEST(Fields, ACalendarTimeIsComposedOfItsBitFields) {
  // The NST's quaternion time (CYGNSS ENG_ADCSIO.csv), here from packet byte 0: year
  // 12 bits at 0.0, day 9 bits at 1.4, hour 5 at 2.5, minute 6 at 3.2, second 6 at
  // 4.0, µs 20 at 4.6. 2022, day 84 (25 March), 21:43:33.638449.
  Field cal = time_code(Encoding::kCalendar);
  cal.calendar.year = {0, 0, 12};
  cal.calendar.day_of_year = {1, 4, 9};
  cal.calendar.hour = {2, 5, 5};
  cal.calendar.minute = {3, 2, 6};
  cal.calendar.second = {4, 0, 6};
  cal.calendar.microsecond = BitSpan{4, 6, 20};
  cal.calendar.first_day = 1;
  std::vector<std::uint8_t> p;
  // By hand: 2022 = 0x7E6 -> 0111 1110 0110; 84 = 0 0101 0100; 21 = 10101; 43 = 101011;
  // 33 = 100001; 638449 = 1001 1011 1101 0111 0001.
  // bits: 011111100110 001010100 10101 101011 100001 10011011110101110001 000000
  p = {0x7E, 0x62, 0xA5, 0x6B, 0x86, 0x6F, 0x7C, 0x40};
  EXPECT_EQ(read_bits(p.data(), cal.calendar.year), 2022u);
  EXPECT_EQ(read_bits(p.data(), cal.calendar.day_of_year), 84u);
  EXPECT_EQ(read_bits(p.data(), cal.calendar.hour), 21u);
  EXPECT_EQ(read_bits(p.data(), cal.calendar.minute), 43u);
  EXPECT_EQ(read_bits(p.data(), cal.calendar.second), 33u);
  EXPECT_EQ(read_bits(p.data(), *cal.calendar.microsecond), 638449u);
  EXPECT_DOUBLE_EQ(read_value(p.data(), cal), 1648244613.638449);
  std::vector<std::uint8_t> out(8, 0);
  write_value(out.data(), cal, 1648244613.638449);
  EXPECT_EQ(out, p);
}

// The decoder's reader takes a shorter path for whole integers and UTC CUC codes: it
// must give read_value()'s value to the bit, for every kind of field, on any bytes.
TEST(Fields, TheDecodersFieldReaderGivesReadValuesValueToTheBit) {
  std::vector<Field> fields = {
      number(Encoding::kSigned, 1, 0, 32, ByteOrder::kBig, {0, 9.313225746154785e-10}),
      number(Encoding::kUnsigned, 0, 0, 16),
      number(Encoding::kUnsigned, 3, 0, 8, ByteOrder::kBig, {-40, 0.5}),
      number(Encoding::kSigned, 2, 0, 24, ByteOrder::kBig, {7}),
      number(Encoding::kSigned, 0, 0, 64),
      number(Encoding::kSigned, 0, 3, 12),                                // not whole bytes
      number(Encoding::kUnsigned, 2, 0, 16, ByteOrder::kLittle),          // little-endian
      number(Encoding::kUnsigned, 1, 0, 16, ByteOrder::kBig, {1, 2, 3}),  // not linear
      number(Encoding::kFloat, 4, 0, 32),
  };
  Field cuc = time_code(Encoding::kCuc);
  cuc.cuc = {4, 2, 946684800};
  cuc.at = {2, 0, 48};
  fields.push_back(cuc);
  cuc.scale = TimeScale::kTai;  // not UTC: the general path
  fields.push_back(cuc);
  std::mt19937_64 rng(11);
  for (int round = 0; round < 1000; ++round) {
    std::vector<std::uint8_t> p(12);
    for (auto& b : p) b = static_cast<std::uint8_t>(rng());
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const double want = read_value(p.data(), fields[i]);
      const double got = FieldReader(fields[i])(p.data());
      if (std::isnan(want)) {
        EXPECT_TRUE(std::isnan(got)) << i;
      } else {
        EXPECT_EQ(got, want) << "field " << i << " round " << round;
      }
    }
  }
}

}  // namespace
}  // namespace staracc::link

namespace staracc::link {
namespace {

// Every counter of the decoder says what it counts: /metrics gives each its own HELP
// line (lib/daemon/src/links.cpp), and the API its key.
TEST(Counters, EveryCounterHasItsOwnHelpText) {
  const auto counters = scalar_counters(LinkCounters{});
  EXPECT_GT(counters.size(), 20u);
  for (const auto& [name, value] : counters) {
    EXPECT_FALSE(counter_help(name).empty()) << name << " has no help text";
    EXPECT_EQ(value, 0u);
  }
  EXPECT_TRUE(counter_help("no_such_counter").empty());
}

}  // namespace
}  // namespace staracc::link
