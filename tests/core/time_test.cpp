// SPDX-License-Identifier: Apache-2.0
#include "staracc/core/time.hpp"

#include <gtest/gtest.h>

namespace staracc {
namespace {

TEST(ParseTime, UnixSecondsWithAndWithoutFraction) {
  EXPECT_DOUBLE_EQ(parse_time("1767225600").value(), 1767225600.0);
  EXPECT_DOUBLE_EQ(parse_time("1767225600.25").value(), 1767225600.25);
}

TEST(ParseTime, Iso8601UtcWithAnyFractionDigits) {
  EXPECT_DOUBLE_EQ(parse_time("2026-01-01T00:00:00Z").value(), 1767225600.0);
  EXPECT_DOUBLE_EQ(parse_time("2026-01-01T00:00:00.5Z").value(), 1767225600.5);
  EXPECT_NEAR(parse_time("2026-01-01T00:00:00.123456789Z").value(), 1767225600.123456789, 1e-6);
  EXPECT_DOUBLE_EQ(parse_time("2026-01-01 00:00:01").value(), 1767225601.0);
  EXPECT_DOUBLE_EQ(parse_time("2000-01-01T00:00:00+00:00").value(), 946684800.0);
  EXPECT_DOUBLE_EQ(parse_time("2024-02-29T12:00:00Z").value(), 1709208000.0);
}

TEST(ParseTime, RefusesWhatIsNotATimeAndSaysWhy) {
  for (const char* bad :
       {"", "abc", "2026-13-01T00:00:00Z", "2026-02-29T00:00:00Z", "2026-01-01T24:00:00Z",
        "2026-01-01T00:00:00+02:00", "2026-01-01", "2026-01-01T00:00:00.Z", "12x"}) {
    const auto r = parse_time(bad);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_NE(r.error().find("bad time"), std::string::npos) << r.error();
  }
}

TEST(FormatIso8601, RoundsToMillisecondsAndCarries) {
  EXPECT_EQ(format_iso8601(1767225600.0), "2026-01-01T00:00:00.000Z");
  EXPECT_EQ(format_iso8601(1767225599.9996), "2026-01-01T00:00:00.000Z");
  EXPECT_EQ(format_iso8601(946684800.123), "2000-01-01T00:00:00.123Z");
}

TEST(FormatIso8601, RoundTripsThroughParse) {
  for (double t : {0.0, 946684800.5, 1709208000.25, 1767225600.999}) {
    EXPECT_NEAR(parse_time(format_iso8601(t)).value(), t, 5e-4);
  }
}

}  // namespace
}  // namespace staracc
