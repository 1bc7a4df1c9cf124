// SPDX-License-Identifier: Apache-2.0
#pragma once
// Time on the ground: UTC seconds since 1970-01-01T00:00:00Z without leap seconds
// (POSIX time), held as a double. At 2026 epochs a double resolves 0.24 µs, far below
// the CUC fine-time step of 15 µs (ICD §3).

#include <string>
#include <string_view>

#include "staracc/core/result.hpp"

namespace staracc {

// Parses "1767225600", "1767225600.25" (unix seconds) or ISO 8601 UTC
// "2026-01-01T00:00:00Z", "2026-01-01T00:00:00.123456Z", "2026-01-01 00:00:00"
// (any number of fraction digits; a trailing Z or +00:00 is accepted, other offsets
// are refused because every time in this service is UTC).
Result<double> parse_time(std::string_view text);

// The wall clock, in those seconds.
double unix_now();

// Formats as ISO 8601 UTC with millisecond digits: "2026-01-01T00:00:00.000Z".
std::string format_iso8601(double unix_seconds);

// Days from 1970-01-01 to year-month-day in the proleptic Gregorian calendar, and back.
std::int64_t days_from_civil(std::int64_t y, unsigned m, unsigned d);
void civil_from_days(std::int64_t days, std::int64_t& y, unsigned& m, unsigned& d);

// Time scales (docs/link.md "Times"). TAI and GPS times are held like unix time, as
// seconds since 1970-01-01T00:00:00 on their own scale; TAI − UTC comes from the
// leap-second table compiled in (IERS Bulletin C, 10 s from 1972 to 37 s since
// 2017-01-01; before 1972 it is taken as 10 s). GPS = TAI − 19 s.
double tai_minus_utc(double utc_unix);
double utc_from_tai(double tai);
double tai_from_utc(double utc_unix);
inline constexpr double kTaiMinusGps = 19.0;

}  // namespace staracc
