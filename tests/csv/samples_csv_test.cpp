// SPDX-License-Identifier: Apache-2.0
#include "staracc/csv/samples_csv.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "staracc/sim/scenario.hpp"

namespace staracc::csv {
namespace {

constexpr const char* kHeader = "unit,time,q0,q1,q2,q3,valid,mode\n";

std::string error_of(const std::string& text) {
  std::istringstream in(text);
  const auto r = read_samples(in, "s.csv");
  return r.ok() ? std::string("(no error)") : r.error();
}

TEST(SamplesCsv, RoundTripsExactly) {
  const sim::SimulatedData d = sim::simulate(sim::pujiang1_scenario(0.05, 3));
  std::stringstream s;
  write_samples(s, d.units);
  const auto back = read_samples(s, "s.csv");
  ASSERT_TRUE(back.ok()) << back.error();
  ASSERT_EQ(back.value().size(), 2u);
  for (std::size_t u = 0; u < 2; ++u) {
    const auto& a = d.units[u];
    const auto& b = back.value()[u];
    EXPECT_EQ(a.name, b.name);
    ASSERT_EQ(a.attitude.size(), b.attitude.size());
    for (std::size_t i = 0; i < a.attitude.size(); ++i) {
      EXPECT_EQ(a.attitude[i].time, b.attitude[i].time);
      EXPECT_EQ(a.attitude[i].q, b.attitude[i].q);
      EXPECT_EQ(a.attitude[i].valid, b.attitude[i].valid);
      EXPECT_EQ(b.aux[i].stars->attitude, a.aux[i].stars->attitude);
      EXPECT_EQ(*b.aux[i].mount_temp_c, *a.aux[i].mount_temp_c);
    }
  }
}

TEST(DualCsv, RoundTripsExactly) {
  const sim::SimulatedData d = sim::simulate(sim::pujiang1_scenario(0.05, 3));
  std::stringstream s;
  write_dual(s, d.dual);
  const auto back = read_dual(s, "d.csv");
  ASSERT_TRUE(back.ok()) << back.error();
  ASSERT_EQ(back.value().size(), d.dual.size());
  for (std::size_t i = 0; i < d.dual.size(); ++i) {
    EXPECT_EQ(back.value()[i].time_b, d.dual[i].time_b);
    EXPECT_EQ(back.value()[i].q_a, d.dual[i].q_a);
    EXPECT_EQ(back.value()[i].orbit, d.dual[i].orbit);
    EXPECT_EQ(back.value()[i].arg_lat_deg, d.dual[i].arg_lat_deg);
  }
}

TEST(SamplesCsv, AcceptsIsoTimesCommentsBlankLinesAndAnyColumnOrder) {
  std::istringstream in(
      "# ground test, night of 2026-05-01\n"
      "time,unit,q0,q1,q2,q3,valid,mode\n"
      "\n"
      "2026-05-01T20:00:00.125Z,A,1,0,0,0,1,2\r\n"
      "1777665602,A,1,0,0,0,1,2\n");
  const auto r = read_samples(in, "s.csv");
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_EQ(r.value()[0].attitude.size(), 2u);
  EXPECT_DOUBLE_EQ(r.value()[0].attitude[0].time, 1777665600.125);
  EXPECT_TRUE(r.value()[0].aux.empty());
}

TEST(SamplesCsv, ErrorsNameTheFileLineAndColumn) {
  EXPECT_EQ(error_of(std::string(kHeader) + "A,0,1,0,0,0,1,2\nA,2,1,x,0,0,1,2\n"),
            "s.csv:3: column 'q1' (4): 'x' is not a finite number");
  EXPECT_EQ(error_of(std::string(kHeader) + "A,0,1,0,0,0,2,2\n"),
            "s.csv:2: column 'valid' (7): 2 is outside 0..1");
  EXPECT_EQ(error_of(std::string(kHeader) + "A,0,1,0,0,0,1\n"),
            "s.csv:2: 7 fields, the header has 8");
  EXPECT_NE(error_of(std::string(kHeader) + "A,yesterday,1,0,0,0,1,2\n")
                .find("s.csv:2: column 'time' (2): bad time 'yesterday'"),
            std::string::npos);
  EXPECT_EQ(error_of(std::string(kHeader) + "A,0,nan,0,0,0,1,2\n"),
            "s.csv:2: column 'q0' (3): 'nan' is not a finite number");
}

TEST(SamplesCsv, RefusesABadHeader) {
  EXPECT_EQ(error_of(""), "s.csv: empty file, expected a header line");
  EXPECT_EQ(error_of("unit,time,q0,q1,q2,q3,valid\n"), "s.csv:1: the header has no column 'mode'");
  EXPECT_EQ(error_of("unit,time,q0,q1,q2,q3,valid,mode,stars\n"),
            "s.csv:1: unknown column 'stars' in the header");
  EXPECT_EQ(error_of("unit,time,q0,q1,q2,q3,valid,mode,guide\n"),
            "s.csv: star counts need all three columns detected, guide and attitude_stars");
}

// The API's sample CSV: every auxiliary column, a cell left empty where the telemetry
// had no value; a row with none has no auxiliary sample.
TEST(SamplesCsv, EmptyAuxiliaryCellsAreValuesTheRowDoesNotHave) {
  std::istringstream in(
      "unit,time,q0,q1,q2,q3,valid,mode,detected,guide,attitude_stars,mount_temp_c,"
      "detector_temp_c,gray_dn\n"
      "A,0,1,0,0,0,1,2,12,10,9,-4.5,-20.25,610\n"
      "A,2,1,0,0,0,1,2,,,,-4.5,,\n"
      "A,4,1,0,0,0,1,2,,,,,,\n");
  const auto r = read_samples(in, "s.csv");
  ASSERT_TRUE(r.ok()) << r.error();
  const auto& aux = r.value()[0].aux;
  ASSERT_EQ(aux.size(), 2u);
  EXPECT_EQ(aux[0].stars->guide, 10);
  EXPECT_EQ(*aux[0].detector_temp_c, -20.25);
  EXPECT_EQ(*aux[0].gray_dn, 610);
  EXPECT_FALSE(aux[1].stars);
  EXPECT_EQ(*aux[1].mount_temp_c, -4.5);
  EXPECT_FALSE(aux[1].gray_dn);
  EXPECT_EQ(error_of("unit,time,q0,q1,q2,q3,valid,mode,detected,guide,attitude_stars\n"
                     "A,0,1,0,0,0,1,2,12,,9\n"),
            "s.csv:2: column 'detected' (9): star counts need all three of detected, guide and "
            "attitude_stars");
}

TEST(DualCsv, ChecksTheArgumentOfLatitude) {
  std::istringstream in(
      "time,orbit,arg_lat_deg,time_a,qa0,qa1,qa2,qa3,valid_a,time_b,qb0,qb1,qb2,qb3,valid_b\n"
      "0,1,360,0,1,0,0,0,1,0,1,0,0,0,1\n");
  const auto r = read_dual(in, "d.csv");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error(), "d.csv:2: column 'arg_lat_deg' (3): outside [0, 360)");
}

TEST(SamplesCsv, AMissingFileIsAClearError) {
  const auto r = read_samples_file("/nonexistent/samples.csv");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error(), "/nonexistent/samples.csv: cannot open for reading");
}

}  // namespace
}  // namespace staracc::csv
