// SPDX-License-Identifier: Apache-2.0
#include "staracc/analysis/boresight_angle.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <numbers>
#include <string>

#include "staracc/attitude/rotation.hpp"
#include "synthetic.hpp"

namespace staracc::analysis {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Two units 25.91° apart on an Earth-pointing body, tilted so that the body's motion
// has a component in the plane of the boresights (as the PuJiang-1 scenario).
sim::Scenario pair(double duration_s, std::uint64_t seed = 21) {
  sim::Scenario sc;
  sc.duration_s = duration_s;
  sc.seed = seed;
  sc.body_rate_rad_s = {0, -testing::kOrbitRate, 0};
  sc.body_at_start = attitude::from_rotation_vector(Eigen::Vector3d(0.3, -1.1, 0.5));
  const attitude::Quaternion mount_a =
      attitude::from_rotation_vector(Eigen::Vector3d(167 * kDeg, 0, 0));
  const double s45 = std::sqrt(0.5);
  sim::TrackerSpec a = testing::quiet_tracker("APS");
  a.mount = mount_a;
  sim::TrackerSpec b = testing::quiet_tracker("CCD");
  b.mount = mount_a * attitude::from_rotation_vector(Eigen::Vector3d(s45, s45, 0) * 25.91 * kDeg);
  b.thermal_axis = {s45, s45, 0};
  sc.trackers = {a, b};
  return sc;
}

struct PairRun {
  sim::SimulatedData data;
  PreparedSeries a, b;
  AngleResult result;
};

PairRun run_pair(const sim::Scenario& sc, bool with_series_b = true,
                 const AngleOptions& options = {}) {
  PairRun r{sim::simulate(sc), {}, {}, {}};
  r.a = prepare_series(r.data.units[0].attitude);
  r.b = prepare_series(r.data.units[1].attitude);
  AngleInputs in;
  in.dual = r.data.dual;
  in.series_a = &r.a;
  in.series_b = with_series_b ? &r.b : nullptr;
  in.aux_a = r.data.units[0].aux;
  in.aux_b = r.data.units[1].aux;
  r.result = inter_boresight_angle(in, options);
  return r;
}

// METHODS §4's first paragraph: the pair's samples formed from unit A's 2 s series, as
// for a mission without dual-unit packets.
PairRun run_formed(const sim::Scenario& sc) {
  AngleOptions o;
  o.form_from_series = true;
  o.orbit_period_s = sc.orbit_period_s;
  o.node_unix = sc.node_epoch;
  return run_pair(sc, true, o);
}

TEST(PaperCorrection, ReproducesThePapersArithmetic) {
  EXPECT_NEAR(misalignment_arcsec(0.06, 0.175), 37.8, 1e-9);
  EXPECT_NEAR(misalignment_arcsec(0.06, 0.247), 53.35, 0.005);
  const PaperCorrection p = paper_correction(72.5, 37.8);
  EXPECT_NEAR(p.combined, 34.7, 1e-9);
  EXPECT_NEAR(p.per_unit, 24.5, 0.05);
}

TEST(InterBoresightAngle, ANoiseFreePairGivesTheMountingAngle) {
  sim::Scenario sc = pair(2000);
  sc.trackers[0].exposure_period_s = 0;
  sc.trackers[1].exposure_period_s = 0;
  const PairRun r = run_pair(sc);
  ASSERT_TRUE(r.result.outcome.ok) << r.result.outcome.reason;
  EXPECT_NEAR(r.result.mean_deg, 25.91, 1e-9);
  EXPECT_LT(r.result.angle_3sigma_arcsec, 1e-6);
  EXPECT_NEAR(r.result.bias_arcsec, 0.0, 1e-5);
}

TEST(InterBoresightAngle, AlignedRemovesTheExposureMisalignmentTheRawResultCarries) {
  sim::Scenario sc = pair(3 * 5700.0);
  sc.trackers[0].noise_arcsec = {2, 2, 10};
  sc.trackers[1].noise_arcsec = {2, 2, 10};
  sc.trackers[0].exposure_period_s = 0.330;  // mid-times then differ by 0 to 330 ms
  sc.trackers[1].exposure_period_s = 0.247;
  sc.trackers[1].exposure_phase_s = 0.1;
  const PairRun r = run_pair(sc);
  ASSERT_TRUE(r.result.aligned.outcome.ok) << r.result.aligned.outcome.reason;
  const double truth = r.data.truth.angle_error_3sigma_arcsec;
  EXPECT_GT(r.result.angle_3sigma_arcsec, 1.3 * truth) << "raw " << r.result.angle_3sigma_arcsec;
  EXPECT_NEAR(r.result.aligned.angle_3sigma_arcsec, truth, 0.1 * truth);
  EXPECT_EQ(r.result.aligned.method, "spline");
  EXPECT_NEAR(r.result.aligned.mean_deg, 25.91, 2.0 / 3600);
  EXPECT_LE(r.result.dt_max_s, 0.330);
  EXPECT_NEAR(r.result.omega_deg_s, r.data.truth.sky_rate_deg_s,
              0.01 * r.data.truth.sky_rate_deg_s);
  EXPECT_EQ(r.result.omega_source, "measured");
}

TEST(InterBoresightAngle, WithoutUnitBsSeriesItAlignsBySlerpOfTheDualSamples) {
  sim::Scenario sc = pair(2 * 5700.0);
  sc.trackers[0].noise_arcsec = {2, 2, 10};
  sc.trackers[1].noise_arcsec = {2, 2, 10};
  sc.trackers[0].exposure_period_s = 0.330;
  sc.trackers[1].exposure_period_s = 0.247;
  const PairRun r = run_pair(sc, /*with_series_b=*/false);
  ASSERT_TRUE(r.result.aligned.outcome.ok);
  EXPECT_EQ(r.result.aligned.method, "slerp");
  const double truth = r.data.truth.angle_error_3sigma_arcsec;
  EXPECT_NEAR(r.result.aligned.angle_3sigma_arcsec, truth, 0.1 * truth);
}

TEST(InterBoresightAngle, TheOrbitPeriodTermAndItsTemperatureAreFound) {
  sim::Scenario sc = pair(2 * 5700.0);
  sc.trackers[1].thermal_error_arcsec = 4;
  sc.trackers[1].mount_temp_swing_c = 4;
  sc.trackers[0].noise_arcsec = {0.5, 0.5, 3};
  const PairRun r = run_pair(sc);
  ASSERT_TRUE(r.result.orbit.outcome.ok) << r.result.orbit.outcome.reason;
  EXPECT_TRUE(r.result.orbit_from_aligned);
  EXPECT_NEAR(r.result.orbit.amplitude_arcsec, 4.0, 0.4);
  ASSERT_TRUE(r.result.orbit_raw.outcome.ok);
  EXPECT_NEAR(r.result.orbit_raw.amplitude_arcsec, 4.0, 0.4);
  ASSERT_TRUE(r.result.temperature_b.outcome.ok);
  EXPECT_GT(std::abs(r.result.temperature_b.r), 0.9);
  // Unit A's temperature is constant here: no correlation can be made.
  EXPECT_FALSE(r.result.temperature_a.outcome.ok);
}

TEST(InterBoresightAngle, LessThanHalfAnOrbitGivesNoOrbitFit) {
  const PairRun r = run_pair(pair(1000));
  EXPECT_TRUE(r.result.outcome.ok);
  EXPECT_FALSE(r.result.orbit.outcome.ok);
  EXPECT_NE(r.result.orbit.outcome.reason.find("argument of latitude"), std::string::npos);
  EXPECT_FALSE(r.result.orbit_raw.outcome.ok);
}

// METHODS §4 step 7: the raw α carries the exposure misalignment's noise, which the
// fit of a 2″ orbit term takes up; the aligned α does not.
TEST(InterBoresightAngle, TheOrbitTermOfTheAlignedAngleIsCloserToTheTruthThanTheRawFit) {
  double worst_aligned = 0, worst_raw = 0;
  std::string fits;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    sim::Scenario sc = sim::pujiang1_scenario(1, seed);
    sc.trackers[1].thermal_error_arcsec = 2;
    const PairRun r = run_pair(sc);
    ASSERT_TRUE(r.result.orbit.outcome.ok) << r.result.orbit.outcome.reason;
    ASSERT_TRUE(r.result.orbit_from_aligned);
    ASSERT_TRUE(r.result.orbit_raw.outcome.ok);
    const double truth = sc.trackers[1].thermal_error_arcsec;
    worst_aligned = std::max(worst_aligned, std::abs(r.result.orbit.amplitude_arcsec - truth));
    worst_raw = std::max(worst_raw, std::abs(r.result.orbit_raw.amplitude_arcsec - truth));
    fits += " aligned " + std::to_string(r.result.orbit.amplitude_arcsec) + " raw " +
            std::to_string(r.result.orbit_raw.amplitude_arcsec) + ";";
  }
  // Six orbits give aligned 1.8–2.2″ and raw 1.2–1.6″ for the 2″ term.
  EXPECT_LT(worst_aligned, 0.5) << fits;
  EXPECT_GT(worst_raw, 2 * worst_aligned) << fits;
}

// The orbit term's significance (docs/methods.md "Uncertainty"): a unit without a
// thermal term gives a small amplitude that the test calls not detected on about 19
// orbits in 20; a 2″ term is detected on every orbit, its interval holding the truth.
TEST(InterBoresightAngle, AnOrbitTermIsDetectedWhereThereIsOneAndNotWhereThereIsNone) {
  int false_detections = 0, held = 0;
  std::string fits;
  const int orbits = 16;
  for (std::uint64_t seed = 1; seed <= orbits; ++seed) {
    sim::Scenario none = sim::pujiang1_scenario(1, seed);
    for (sim::TrackerSpec& t : none.trackers) t.thermal_error_arcsec = 0;
    const OrbitTerm quiet = run_pair(none).result.orbit;
    ASSERT_TRUE(quiet.outcome.ok) << quiet.outcome.reason;
    if (quiet.detected) ++false_detections;
    fits += " none " + std::to_string(quiet.amplitude_arcsec) + " p " +
            std::to_string(quiet.p_value) + ";";
    if (seed > 6) continue;
    sim::Scenario two = sim::pujiang1_scenario(1, seed);
    two.trackers[1].thermal_error_arcsec = 2;
    const OrbitTerm term = run_pair(two).result.orbit;
    EXPECT_TRUE(term.detected) << term.amplitude_arcsec << " p " << term.p_value;
    EXPECT_LE(term.bounds.lower, term.amplitude_arcsec);
    EXPECT_GE(term.bounds.upper, term.amplitude_arcsec);
    if (term.bounds.lower <= 2 && 2 <= term.bounds.upper) ++held;
    fits += " two " + std::to_string(term.amplitude_arcsec) + " [" +
            std::to_string(term.bounds.lower) + ", " + std::to_string(term.bounds.upper) + "];";
  }
  EXPECT_LE(false_detections, 3) << fits;
  EXPECT_GE(held, 5) << fits;
}

TEST(InterBoresightAngle, WithoutDualSamplesThePairIsFormedFromUnitAsSeries) {
  sim::Scenario sc = pair(2 * 5700.0);
  sc.trackers[0].noise_arcsec = {0.5, 0.5, 3};
  sc.trackers[1].noise_arcsec = {0.5, 0.5, 3};
  sc.trackers[0].exposure_period_s = 0.330;
  sc.trackers[1].exposure_period_s = 0.247;
  sc.trackers[1].thermal_error_arcsec = 4;
  sc.trackers[1].mount_temp_swing_c = 4;
  const PairRun r = run_formed(sc);
  ASSERT_TRUE(r.result.outcome.ok) << r.result.outcome.reason;
  EXPECT_EQ(r.result.source, PairSource::kUnitASeries);
  EXPECT_EQ(r.result.input, r.a.sample_count());  // one per prepared sample of unit A
  EXPECT_FALSE(r.result.raw.ok);
  EXPECT_NE(r.result.raw.reason.find("only the aligned figures apply"), std::string::npos);
  ASSERT_TRUE(r.result.aligned.outcome.ok) << r.result.aligned.outcome.reason;
  EXPECT_EQ(r.result.aligned.method, "spline");
  // Unit B's first and last samples bound its spline: a t_A outside is left out.
  EXPECT_LE(r.result.aligned.left_out, 2u);
  EXPECT_EQ(r.result.aligned.samples + r.result.aligned.left_out, r.result.input);
  const double truth = r.data.truth.angle_error_3sigma_arcsec;
  EXPECT_NEAR(r.result.aligned.angle_3sigma_arcsec, truth, 0.1 * truth);
  EXPECT_NEAR(r.result.aligned.mean_deg, 25.91, 2.0 / 3600);
  EXPECT_EQ(r.result.omega_source, "measured");
  // The orbit term, with u from the orbit clock, and the temperature it follows.
  ASSERT_TRUE(r.result.orbit.outcome.ok) << r.result.orbit.outcome.reason;
  EXPECT_TRUE(r.result.orbit_from_aligned);
  EXPECT_NEAR(r.result.orbit.amplitude_arcsec, 4.0, 0.4);
  EXPECT_FALSE(r.result.orbit_raw.outcome.ok);
  ASSERT_TRUE(r.result.temperature_b.outcome.ok);
  EXPECT_GT(std::abs(r.result.temperature_b.r), 0.9);
}

TEST(InterBoresightAngle, FormedWithoutUnitBsSeriesEverySampleIsLeftOut) {
  sim::Scenario sc = pair(600);
  AngleOptions o;
  o.form_from_series = true;
  const PairRun r = run_pair(sc, /*with_series_b=*/false, o);
  ASSERT_TRUE(r.result.outcome.ok);
  EXPECT_FALSE(r.result.aligned.outcome.ok);
  EXPECT_EQ(r.result.aligned.left_out, r.result.input);
  EXPECT_NE(r.result.aligned.outcome.reason.find("insufficient data"), std::string::npos);
}

TEST(InterBoresightAngle, InvalidSamplesAreCountedAndTooFewAreInsufficient) {
  sim::Scenario sc = pair(40);
  sc.trackers[1].invalid = {{0, 1000}};
  const PairRun r = run_pair(sc);
  EXPECT_FALSE(r.result.outcome.ok);
  EXPECT_EQ(r.result.invalid, r.result.input);
  EXPECT_NE(r.result.outcome.reason.find("insufficient data"), std::string::npos);
}

TEST(InterBoresightAngle, WithoutAnySeriesTheSkyRateIsTheMissionConstant) {
  const sim::SimulatedData d = sim::simulate(pair(600));
  AngleInputs in;
  in.dual = d.dual;
  const AngleResult r = inter_boresight_angle(in);
  EXPECT_EQ(r.omega_source, "mission constant");
  EXPECT_DOUBLE_EQ(r.omega_deg_s, 0.06);
}

}  // namespace
}  // namespace staracc::analysis
