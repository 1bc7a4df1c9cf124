#include "staracc/analysis/total_error.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "synthetic.hpp"

namespace staracc::analysis {
namespace {

using testing::one_unit;
using testing::prepared;
using testing::quiet_tracker;

// A sine of amplitude a has σ = a/√2, so 3σ = 3a/√2.
double sine_3sigma(double amplitude) { return 3.0 * amplitude / std::sqrt(2.0); }

TEST(TotalError, AFieldOfViewPeriodErrorOfTwentySecondsShows) {
  sim::TrackerSpec t = quiet_tracker("A");
  t.fov_error_arcsec = {2.0, 0, 0};
  t.fov_error_period_s = 20;
  const TotalResult r = total_error(prepared(sim::simulate(one_unit(4000, t))));
  ASSERT_TRUE(r.outcome.ok) << r.outcome.reason;
  EXPECT_NEAR(r.total.x, sine_3sigma(2.0), 0.1 * sine_3sigma(2.0));
  EXPECT_LT(r.total.y, 0.05);
  EXPECT_EQ(r.window, 80u);
  EXPECT_EQ(r.degree, 7u);
}

TEST(TotalError, AThousandSecondErrorIsAbsorbedByTheWindow) {
  // The blind spot: a degree-7 fit over 160 s follows errors slower than a minute.
  sim::TrackerSpec t = quiet_tracker("A");
  t.fov_error_arcsec = {2.0, 0, 0};
  t.fov_error_period_s = 1000;
  const TotalResult r = total_error(prepared(sim::simulate(one_unit(4000, t))));
  ASSERT_TRUE(r.outcome.ok);
  EXPECT_LT(r.total.x, 0.02 * sine_3sigma(2.0)) << r.total.x;
}

TEST(TotalError, WhiteNoiseGivesTotalNearItsThreeSigma) {
  // The residual of a least-squares fit keeps (1 − p/W) of the variance on average.
  sim::TrackerSpec t = quiet_tracker("A");
  t.noise_arcsec = {1.0, 1.0, 7.0};
  const TotalResult r = total_error(prepared(sim::simulate(one_unit(20000, t, 9))));
  ASSERT_TRUE(r.outcome.ok);
  EXPECT_NEAR(r.total.x, 3.0, 0.1 * 3.0);
  EXPECT_NEAR(r.total.z, 21.0, 0.1 * 21.0);
  EXPECT_EQ(r.coverage.samples, 10001u);
}

TEST(TotalError, EverySampleOfALongSegmentGetsOneResidual) {
  sim::TrackerSpec t = quiet_tracker("A");
  t.noise_arcsec = {1, 1, 1};
  t.invalid = {{200, 210}};  // 100 samples, a gap, then 146
  const TotalResult r = total_error(prepared(sim::simulate(one_unit(500, t))));
  EXPECT_EQ(r.coverage.segments, 2u);
  EXPECT_EQ(r.coverage.samples, 100u + 146u);
}

TEST(TotalError, SegmentsShorterThanTheWindowAreInsufficient) {
  sim::TrackerSpec t = quiet_tracker("A");
  t.invalid = {{100, 110}};  // 50 and 46 samples
  const TotalResult r = total_error(prepared(sim::simulate(one_unit(200, t))));
  EXPECT_FALSE(r.outcome.ok);
  EXPECT_EQ(r.coverage.segments_skipped, 2u);
  EXPECT_NE(r.outcome.reason.find("insufficient data"), std::string::npos);
}

TEST(Lsfe, IsTheQuadratureRemainderAndNeverNegative) {
  const Axes l = low_spatial_frequency_error({5, 3, 10}, {3, 4, 6});
  EXPECT_DOUBLE_EQ(l.x, 4.0);
  EXPECT_DOUBLE_EQ(l.y, 0.0);
  EXPECT_DOUBLE_EQ(l.z, 8.0);
}

}  // namespace
}  // namespace staracc::analysis
