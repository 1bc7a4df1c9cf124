// SPDX-License-Identifier: Apache-2.0
#include "staracc/analysis/total_error.hpp"

#include <gtest/gtest.h>

#include <Eigen/QR>
#include <algorithm>
#include <cmath>

#include "staracc/attitude/rotation.hpp"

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

namespace staracc::analysis {
namespace {

// METHODS §3 taken literally, one Householder QR least-squares solve per sample in
// the per-window normalised time: the reference the fast sliding fit must match.
std::vector<AxisSample> reference_residuals(const PreparedSeries& series, std::size_t w,
                                            std::size_t degree) {
  std::vector<AxisSample> out;
  const auto m = static_cast<Eigen::Index>(degree + 1);
  for (const Segment& seg : series.segments) {
    const std::size_t n = seg.size();
    if (n < w) continue;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t s = std::min(i >= w / 2 ? i - w / 2 : 0, n - w);
      const double t_mid = 0.5 * (seg.t[s] + seg.t[s + w - 1]);
      const double h = 0.5 * (seg.t[s + w - 1] - seg.t[s]);
      Eigen::MatrixXd a(static_cast<Eigen::Index>(w), m);
      Eigen::MatrixXd y(static_cast<Eigen::Index>(w), 4);
      for (std::size_t k = 0; k < w; ++k) {
        const double tau = (seg.t[s + k] - t_mid) / h;
        for (Eigen::Index j = 0; j < m; ++j) a(static_cast<Eigen::Index>(k), j) = std::pow(tau, j);
        const attitude::Quaternion& q = seg.q[s + k];
        y.row(static_cast<Eigen::Index>(k)) << q.q0, q.q1, q.q2, q.q3;
      }
      const Eigen::MatrixXd c = a.householderQr().solve(y);
      const double tau_i = (seg.t[i] - t_mid) / h;
      Eigen::RowVectorXd p(m);
      for (Eigen::Index j = 0; j < m; ++j) p(j) = std::pow(tau_i, j);
      const Eigen::RowVector4d f = p * c;
      const attitude::Quaternion ref = attitude::normalized({f(0), f(1), f(2), f(3)});
      const attitude::SensorAngles d = attitude::sensor_angles(attitude::conjugate(ref) * seg.q[i]);
      out.push_back({seg.t[i], d.x * kArcsecPerRad, d.y * kArcsecPerRad, d.z * kArcsecPerRad});
    }
  }
  return out;
}

TEST(SlidingWindowResiduals, MatchAPerWindowQrFitOfEverySample) {
  // Jittered exposure times, noise, a field-of-view error and two segments.
  sim::TrackerSpec t = testing::quiet_tracker("A");
  t.noise_arcsec = {1.0, 1.0, 7.0};
  t.fov_error_arcsec = {1, 1, 5};
  t.exposure_period_s = 0.330;
  t.invalid = {{1000, 1010}};
  const PreparedSeries series = testing::prepared(sim::simulate(testing::one_unit(3000, t, 17)));
  for (std::size_t degree : {3u, 7u}) {
    const std::vector<AxisSample> fast = sliding_window_residuals(series, {80, degree});
    const std::vector<AxisSample> ref = reference_residuals(series, 80, degree);
    ASSERT_EQ(fast.size(), ref.size());
    double worst = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) {
      ASSERT_EQ(fast[i].time, ref[i].time);
      worst = std::max({worst, std::abs(fast[i].x - ref[i].x), std::abs(fast[i].y - ref[i].y),
                        std::abs(fast[i].z - ref[i].z)});
    }
    EXPECT_LT(worst, 1e-6) << "degree " << degree << ": worst residual difference " << worst
                           << " arcsec";
  }
}

}  // namespace
}  // namespace staracc::analysis

#include "staracc/analysis/interval.hpp"

namespace staracc::analysis {
namespace {

UnitResult one_unit_result(const sim::TrackerSpec& t, double duration_s, std::uint64_t seed) {
  const sim::SimulatedData d = sim::simulate(testing::one_unit(duration_s, t, seed));
  IntervalInput in;
  in.units = d.units;
  in.unit_a = "A";
  in.unit_b = "";
  const IntervalResult r = analyze_interval(in);
  return r.units.at(0);
}

// White noise alone: the window keeps g of its variance, and g is what the corrected
// LSFE takes off, so nothing is left to be a figure: an upper bound, never a 0.
TEST(LsfeCorrected, OfWhiteNoiseAloneIsAnUpperBoundNotAZero) {
  sim::TrackerSpec t = testing::quiet_tracker("A");
  t.noise_arcsec = {1.0, 1.0, 7.0};
  const UnitResult u = one_unit_result(t, 5700, 5);
  const CorrectedLsfe& c = u.lsfe_corrected;
  ASSERT_TRUE(c.outcome.ok) << c.outcome.reason;
  EXPECT_GT(c.white_gain, 0.92);  // 1 − 8/80 on average over the windows, more inside
  EXPECT_LT(c.white_gain, 0.95);
  const double w = u.nea.nea_detrended.x / std::sqrt(2.0);
  EXPECT_NEAR(u.total.total.x * u.total.total.x / (c.white_gain * w * w), 1.0, 0.05);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_TRUE(c.upper_bound_only[i]) << i;
  EXPECT_EQ(c.bounds.x.lower, 0.0);
  EXPECT_GT(c.bounds.x.upper, 0.0);
  EXPECT_LT(c.bounds.x.upper, 1.0);  // of a 3σ noise of 3″: what one orbit can say
}

// A field-of-view error of 3σ 1.48″ under a noise of 3″: the paper's LSFE, which takes
// off all of nea_white², is low; the corrected one is within 10 % and shown above 0.
TEST(LsfeCorrected, RecoversAFieldOfViewErrorThePapersHidesUnderTheNoise) {
  sim::TrackerSpec t = testing::quiet_tracker("A");
  t.noise_arcsec = {1.0, 1.0, 7.0};
  t.fov_error_arcsec = {0.7, 0.7, 0};
  t.fov_error_period_s = 20;
  const UnitResult u = one_unit_result(t, 11400, 3);
  const CorrectedLsfe& c = u.lsfe_corrected;
  ASSERT_TRUE(c.outcome.ok) << c.outcome.reason;
  const double truth = sine_3sigma(0.7);
  for (std::size_t i = 0; i < 2; ++i) EXPECT_FALSE(c.upper_bound_only[i]) << i;
  EXPECT_NEAR(c.value.x, truth, 0.1 * truth);
  EXPECT_NEAR(c.value.y, truth, 0.1 * truth);
  EXPECT_LT(u.lsfe.x, c.value.x);
  EXPECT_LT(c.bounds.x.lower, truth);
  EXPECT_GT(c.bounds.x.upper, truth);
}

}  // namespace
}  // namespace staracc::analysis
