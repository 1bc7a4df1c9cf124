// SPDX-License-Identifier: Apache-2.0
#include "staracc/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <algorithm>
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

// Two data sets one after the other join as one mission's: the second's first read is
// the first's last, with the same exposure time and the same attitude but for the
// noise (a day, then the next, as the demo feeds them).
TEST(Simulate, ConsecutiveDataSetsJoinAtTheSameAttitude) {
  const Scenario first = pujiang1_scenario(1.0, 1);
  Scenario second = pujiang1_scenario(1.0, 2);
  second.start_time = first.start_time + first.duration_s;
  const SimulatedData a = simulate(first), b = simulate(second);
  for (std::size_t u = 0; u < 2; ++u) {
    const telemetry::AttitudeSample& last = a.units[u].attitude.back();
    const telemetry::AttitudeSample& next = b.units[u].attitude.front();
    EXPECT_EQ(last.time, next.time) << u;
    const double dot = std::abs(last.q.q0 * next.q.q0 + last.q.q1 * next.q.q1 +
                                last.q.q2 * next.q.q2 + last.q.q3 * next.q.q3);
    const double apart_arcsec = 2 * std::acos(std::min(1.0, dot)) * 206264.806;
    EXPECT_LT(apart_arcsec, 60.0) << u;  // the two draws of noise, nothing else
  }
  EXPECT_EQ(b.dual.front().orbit, 2u);
}

// --noise UNIT=FACTOR@ORBIT: the unit's white noise times the factor from that orbit on.
TEST(Simulate, ANoiseStepTakesEffectFromItsOrbit) {
  Scenario sc = pujiang1_scenario(2.0, 5);
  sc.trackers[1].noise_step_orbit = 2;
  sc.trackers[1].noise_step_factor = 3;
  const SimulatedData stepped = simulate(sc);
  const SimulatedData plain = simulate(pujiang1_scenario(2.0, 5));
  // Differences from the same day without the step: none in orbit 1, the noise
  // doubled (3 − 1) in orbit 2.
  const auto& s = stepped.units[1].attitude;
  const auto& p = plain.units[1].attitude;
  ASSERT_EQ(s.size(), p.size());
  double before = 0, after = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    const double d = std::abs(s[k].q.q1 - p[k].q.q1) + std::abs(s[k].q.q2 - p[k].q.q2);
    // By the read time (the exposure is up to 0.25 s before it).
    (stepped.units[1].aux[k].time - sc.start_time < 5700 ? before : after) += d;
  }
  EXPECT_EQ(before, 0.0);
  EXPECT_GT(after, 0.0);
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

namespace staracc::sim {
namespace {

double sq(double v) { return v * v; }

// Per orbit and unit, the terms are what the whole error is made of: their variances add
// up to its variance (the terms are independent, so the cross terms are small).
TEST(OrbitTruth, TheTermsOfEachOrbitAddUpToItsWholeError) {
  Scenario sc = pujiang1_scenario(2.0, 21);
  sc.trackers[0].gauss_markov_arcsec = {2, 2, 14};
  sc.trackers[0].gauss_markov_tau_s = 900;
  sc.trackers[1].slow_error_arcsec = {3, 3, 20};
  sc.trackers[1].slow_error_period_s = 3000;
  sc.vary_systematics = 0.3;
  const SimulatedData d = simulate(sc);
  ASSERT_EQ(d.truth.orbits.size(), 3u);  // two whole orbits and the first read of a third
  EXPECT_EQ(d.truth.orbits[0].orbit, 1u);
  EXPECT_EQ(d.truth.orbits[1].orbit, 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const OrbitTruth& o = d.truth.orbits[k];
    ASSERT_EQ(o.units.size(), 2u);
    for (const OrbitUnitTruth& u : o.units) {
      EXPECT_GT(u.samples, 2700u) << u.name;
      const double parts = sq(u.white_drawn_3sigma.x) + sq(u.fov_3sigma.x) + sq(u.slow_3sigma.x) +
                           sq(u.thermal_3sigma.x) + sq(u.gauss_markov_3sigma.x);
      EXPECT_NEAR(std::sqrt(parts) / u.total_3sigma.x, 1.0, 0.15) << u.name << " orbit " << o.orbit;
      // The model's white noise and the drawn one agree to the draw's spread.
      EXPECT_NEAR(u.white_drawn_3sigma.x / u.white_3sigma.x, 1.0, 0.06) << u.name;
    }
    EXPECT_GT(o.units[0].gauss_markov_3sigma.x, 0.0);
    EXPECT_EQ(o.units[1].gauss_markov_3sigma.x, 0.0);
    EXPECT_GT(o.units[1].slow_3sigma.x, 0.0);
    EXPECT_GT(o.relative_3sigma.x, o.units[0].white_3sigma.x);
  }
}

// --vary-systematics: each seed its own systematic errors, from a generator of their
// own, so the white noise of a seed is the same with them or without.
TEST(OrbitTruth, VariedSystematicsAreEachSeedsOwnAndLeaveItsWhiteNoise) {
  Scenario fixed = pujiang1_scenario(1.0, 5), varied = fixed, other = fixed;
  varied.vary_systematics = 0.3;
  other.vary_systematics = 0.3;
  other.seed = 6;
  const SimulatedData a = simulate(fixed), b = simulate(varied), c = simulate(other);
  const OrbitUnitTruth &fa = a.truth.orbits[0].units[1], &fb = b.truth.orbits[0].units[1],
                       &fc = c.truth.orbits[0].units[1];
  EXPECT_EQ(fa.white_drawn_3sigma.x, fb.white_drawn_3sigma.x);
  EXPECT_NE(fa.fov_3sigma.x, fb.fov_3sigma.x);
  EXPECT_NE(fb.fov_3sigma.x, fc.fov_3sigma.x);
  EXPECT_NE(fb.thermal_3sigma.x, fc.thermal_3sigma.x);
  // Within the spread: a sine of amplitude A·[0.7, 1.3] has 3σ 3A/√2 times that.
  const double nominal = 3 * 1.0 / std::sqrt(2.0);
  EXPECT_GT(fb.fov_3sigma.x, 0.69 * nominal);
  EXPECT_LT(fb.fov_3sigma.x, 1.31 * nominal);
}

// The orbit term: the CCD's thermal term lies in the boresights' plane, so it moves the
// angle by its whole amplitude; without it there is none.
TEST(OrbitTruth, TheOrbitTermIsTheThermalTermInTheAngle) {
  const SimulatedData with = simulate(pujiang1_scenario(1.0, 8));
  EXPECT_NEAR(with.truth.orbits[0].orbit_amplitude_arcsec, 4.0, 0.4);
  Scenario sc = pujiang1_scenario(1.0, 8);
  sc.trackers[1].thermal_error_arcsec = 0;
  EXPECT_LT(simulate(sc).truth.orbits[0].orbit_amplitude_arcsec, 1e-6);
}

// A Gauss–Markov error has the standard deviation it was given, over a run long against
// its correlation time.
TEST(OrbitTruth, AGaussMarkovErrorHasItsStandardDeviation) {
  Scenario sc = pujiang1_scenario(1.0, 3);
  sc.trackers[0].gauss_markov_arcsec = {2, 2, 14};
  sc.trackers[0].gauss_markov_tau_s = 60;
  const SimulatedData d = simulate(sc);
  const OrbitUnitTruth& u = d.truth.orbits[0].units[0];
  EXPECT_NEAR(u.gauss_markov_3sigma.x, 6.0, 0.6);
  EXPECT_NEAR(u.gauss_markov_3sigma.z, 42.0, 4.2);
}

}  // namespace
}  // namespace staracc::sim
