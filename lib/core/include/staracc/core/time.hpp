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

}  // namespace staracc
