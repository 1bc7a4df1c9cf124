#include "staracc/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace staracc::sim {
namespace {

TEST(Pujiang1Scenario, ReadsEveryTwoSecondsAndPairsEverySixteen) {
  const SimulatedData d = simulate(pujiang1_scenario(1.0, 1));
  ASSERT_EQ(d.units.size(), 2u);
  EXPECT_EQ(d.units[0].name, "APS");
  EXPECT_EQ(d.units[1].name, "CCD");
  EXPECT_EQ(d.units[0].attitude.size(), 2851u);  // 5 700 s / 2 s + 1
  EXPECT_EQ(d.dual.size(), 357u);                // every 8th read
  EXPECT_DOUBLE_EQ(d.dual[1].time - d.dual[0].time, 16.0);
}

TEST(Pujiang1Scenario, ExposuresLagTheReadByLessThanOneExposurePeriod) {
  const SimulatedData d = simulate(pujiang1_scenario(0.2, 2));
  for (std::size_t u = 0; u < 2; ++u) {
    const double period = u == 0 ? 0.330 : 0.247;
    for (std::size_t k = 0; k < d.units[u].attitude.size(); ++k) {
      const double lag = d.units[u].aux[k].time - d.units[u].attitude[k].time;
      ASSERT_GE(lag, 0.0);
      ASSERT_LT(lag, period + 1e-9);
    }
  }
  for (const auto& s : d.dual) {
    EXPECT_LE(std::abs(s.time_b - s.time_a), 0.330);
  }
}

TEST(Pujiang1Scenario, OrbitNumberAndArgumentOfLatitudeFollowTheNode) {
  const SimulatedData d = simulate(pujiang1_scenario(2.1, 3));
  EXPECT_EQ(d.dual.front().orbit, 1u);
  EXPECT_NEAR(d.dual.front().arg_lat_deg, 0.0, 1e-12);
  for (const auto& s : d.dual) {
    const double since = s.time - d.dual.front().time;
    EXPECT_EQ(s.orbit, 1u + static_cast<unsigned>(std::floor(since / 5700.0)));
    EXPECT_GE(s.arg_lat_deg, 0.0);
    EXPECT_LT(s.arg_lat_deg, 360.0);
  }
  EXPECT_EQ(d.dual.back().orbit, 3u);
}

TEST(Pujiang1Scenario, TheCcdIsInvalidTwoMinutesPerOrbitAndTheTruthIsSane) {
  const SimulatedData d = simulate(pujiang1_scenario(1.0, 4));
  std::size_t invalid = 0;
  for (const auto& s : d.units[1].attitude) invalid += s.valid ? 0 : 1;
  EXPECT_EQ(invalid, 60u);
  EXPECT_NEAR(d.truth.inter_boresight_deg, 25.91, 1e-9);
  EXPECT_NEAR(d.truth.sky_rate_deg_s, 0.06, 0.005);
  EXPECT_GT(d.truth.units[0].noise_3sigma_arcsec.z, 6 * d.truth.units[0].noise_3sigma_arcsec.x);
}

TEST(Simulate, IsDeterministicForASeed) {
  const SimulatedData a = simulate(pujiang1_scenario(0.1, 9));
  const SimulatedData b = simulate(pujiang1_scenario(0.1, 9));
  const SimulatedData c = simulate(pujiang1_scenario(0.1, 10));
  EXPECT_EQ(a.units[0].attitude[100].q, b.units[0].attitude[100].q);
  EXPECT_NE(a.units[0].attitude[100].q, c.units[0].attitude[100].q);
}

}  // namespace
}  // namespace staracc::sim
