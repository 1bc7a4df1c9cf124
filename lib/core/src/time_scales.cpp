// SPDX-License-Identifier: Apache-2.0
// TAI − UTC from the leap-second table (IERS Bulletin C). A new leap second is a new
// line here and a release: the service runs on closed ground networks and fetches
// nothing at run time.

#include <array>
#include <utility>

#include "staracc/core/time.hpp"

namespace staracc {
namespace {

struct Step {
  int year;
  unsigned month;
  double tai_minus_utc;  // from 00:00 UTC of the first of that month
};

constexpr std::array<Step, 28> kLeapSeconds{{
    {1972, 1, 10}, {1972, 7, 11}, {1973, 1, 12}, {1974, 1, 13}, {1975, 1, 14}, {1976, 1, 15},
    {1977, 1, 16}, {1978, 1, 17}, {1979, 1, 18}, {1980, 1, 19}, {1981, 7, 20}, {1982, 7, 21},
    {1983, 7, 22}, {1985, 7, 23}, {1988, 1, 24}, {1990, 1, 25}, {1991, 1, 26}, {1992, 7, 27},
    {1993, 7, 28}, {1994, 7, 29}, {1996, 1, 30}, {1997, 7, 31}, {1999, 1, 32}, {2006, 1, 33},
    {2009, 1, 34}, {2012, 7, 35}, {2015, 7, 36}, {2017, 1, 37},
}};

double step_start_utc(const Step& s) {
  return static_cast<double>(days_from_civil(s.year, s.month, 1)) * 86400.0;
}

}  // namespace

double tai_minus_utc(double utc_unix) {
  double offset = kLeapSeconds.front().tai_minus_utc;
  for (const Step& s : kLeapSeconds) {
    if (utc_unix >= step_start_utc(s)) offset = s.tai_minus_utc;
  }
  return offset;
}

double utc_from_tai(double tai) {
  // A step starts at its UTC time plus its new offset on the TAI scale. The leap second
  // itself (23:59:60) has no POSIX time: it reads as the first second of the next day.
  double offset = kLeapSeconds.front().tai_minus_utc;
  for (const Step& s : kLeapSeconds) {
    if (tai >= step_start_utc(s) + s.tai_minus_utc) offset = s.tai_minus_utc;
  }
  return tai - offset;
}

double tai_from_utc(double utc_unix) { return utc_unix + tai_minus_utc(utc_unix); }

}  // namespace staracc
