#include "estimation/gyro_encoder.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "tests/estimation/synthetic_capture.hpp"
#include "tests/support/std_errors_matcher.hpp"

namespace hilt::estimation {
namespace {

using hilt::testing::IsWithinStdErrors;
using testing::SyntheticCapture;
using testing::SyntheticOptions;

constexpr double kDelayTolS =
    1e-6;  // docs/estimation.md bar: |error of dt_ge| <= 1 us (multi-rate)
constexpr double kSingleRateTolS = 2e-6;  // docs/estimation.md bar: one inner rate only
constexpr double kMaxStderrS =
    0.3e-6;  // docs/estimation.md bar: stated standard error at most 0.3 us
constexpr double kHysteresisTolDeg = 2e-5;

// ICD sensor grade, as the heading sees it.
SyntheticOptions grade() {
  SyntheticOptions o;
  o.heading_drift_dph = 0.005;
  o.arw_dpsh = 0.0005;
  o.seed = 11;
  return o;
}

GyroEncoderResult estimate(const SyntheticOptions& o) {
  const CaptureSeries series =
      series_from_samples(testing::to_samples(SyntheticCapture(o).frames()));
  const Segmentation seg = segment(series);
  std::string reason;
  auto r = estimate_gyro_encoder(series, seg, GyroEncoderOptions{}, reason);
  if (!r) ADD_FAILURE() << reason;
  return r.value_or(GyroEncoderResult{});
}

TEST(GyroEncoder, MultiRateGradeWithNuisancesMeetsTheBars) {
  SyntheticOptions o = grade();
  o.dt_ge_s = 3.5e-4;
  o.harmonic_deg = 0.005;
  o.harmonic_phase_deg = 40;
  o.gyro_scale_factor = 5.7e-4;  // 10 ppm, in deg per inner radian
  const GyroEncoderResult r = estimate(o);
  EXPECT_NEAR(r.delay_s, o.dt_ge_s, kDelayTolS);
  EXPECT_LE(r.stderr_s, kMaxStderrS);
  EXPECT_THAT(r.delay_s, IsWithinStdErrors(o.dt_ge_s, r.stderr_s, 3, 1e-8));
  EXPECT_TRUE(r.linearity_checked);
  EXPECT_TRUE(r.linear) << "chi2 " << r.chi2 << " dof " << r.dof;
  EXPECT_LT(std::abs(r.hysteresis_deg), 0.25 * kHysteresisTolDeg);
  ASSERT_EQ(r.rates.size(), 3u);
  for (const RateStair& rs : r.rates) {
    EXPECT_EQ(rs.turnrounds, 2);
    EXPECT_EQ(rs.starts_stops, 4);
    EXPECT_THAT(rs.stair_deg,
                IsWithinStdErrors(2 * rs.rate_dps * o.dt_ge_s, rs.stderr_deg, 4, 1e-7));
  }
  ASSERT_TRUE(r.r_squared.has_value());
  EXPECT_GT(*r.r_squared, 0.999);
  // The harmonic is a nuisance of the model, not of the stair: it is found in the runs.
  for (const HeadingRunFit& run : r.runs) EXPECT_NEAR(run.harmonic1_deg, 0.005, 5e-4);
}

TEST(GyroEncoder, GradeWithoutHysteresisIsNotSignificant) {
  SyntheticOptions o = grade();
  o.seed = 3;
  const GyroEncoderResult r = estimate(o);
  EXPECT_NEAR(r.delay_s, o.dt_ge_s, kDelayTolS);
  EXPECT_TRUE(r.hysteresis_estimated);
  EXPECT_FALSE(r.hysteresis_significant) << r.hysteresis_deg << " +- " << r.hysteresis_stderr_deg;
}

TEST(GyroEncoder, StepSignFollowsCosOuterAndTheStairDoesNot) {
  SyntheticOptions o;
  o.rates_dps = {6};
  o.dt_ge_s = 3.5e-4;
  const GyroEncoderResult r = estimate(o);
  int checked = 0;
  for (const InnerEvent& e : r.events) {
    if (e.kind != "turn_round") continue;
    // Forward -> backward: heading after - before = -2 w dt cos(phi_out).
    EXPECT_NEAR(e.step_deg, -2 * 6 * o.dt_ge_s * e.cos_outer, 2e-6);
    EXPECT_NEAR(e.stair_deg, 2 * 6 * o.dt_ge_s, 2e-6);
    ++checked;
  }
  EXPECT_EQ(checked, 2);
}

TEST(GyroEncoder, NegativeDelayGivesNegativeStairs) {
  SyntheticOptions o;
  o.rates_dps = {6, 12};
  o.dt_ge_s = -1.3e-3;
  const GyroEncoderResult r = estimate(o);
  EXPECT_NEAR(r.delay_s, o.dt_ge_s, kDelayTolS);
  for (const RateStair& rs : r.rates) EXPECT_LT(rs.stair_deg, 0);
}

TEST(GyroEncoder, HysteresisIsSeparatedFromTheDelay) {
  SyntheticOptions o = grade();
  o.dt_ge_s = 2.8e-4;
  o.error_after_forward_deg = 1e-4;
  o.error_after_backward_deg = -1e-4;  // h = e_f - e_b = 2e-4 deg
  const GyroEncoderResult r = estimate(o);
  EXPECT_TRUE(r.hysteresis_estimated);
  EXPECT_NEAR(r.hysteresis_deg, 2e-4, kHysteresisTolDeg);
  EXPECT_TRUE(r.hysteresis_significant);
  EXPECT_NEAR(r.delay_s, o.dt_ge_s, kDelayTolS);
  EXPECT_TRUE(r.linear);
}

TEST(GyroEncoder, OneRateOnlyLeavesLinearityUncheckedButSeparatesHysteresis) {
  SyntheticOptions o = grade();
  o.rates_dps = {6};
  o.cycles = 4;
  o.dt_ge_s = -4.1e-4;
  o.error_after_backward_deg = -2e-4;
  const GyroEncoderResult r = estimate(o);
  EXPECT_FALSE(r.linearity_checked);
  EXPECT_FALSE(r.r_squared.has_value());
  EXPECT_NEAR(r.delay_s, o.dt_ge_s, kSingleRateTolS);
  EXPECT_TRUE(r.hysteresis_estimated);
  EXPECT_NEAR(r.hysteresis_deg, 2e-4, 3 * kHysteresisTolDeg);
  ASSERT_EQ(r.rates.size(), 1u);
  EXPECT_EQ(r.rates[0].turnrounds, 14);  // 7 per step, steps 1 and 3
}

TEST(GyroEncoder, DroppedFramesDoNotBiasTheStair) {
  SyntheticOptions o = grade();
  o.rates_dps = {6, 12};
  o.drop_rate = 0.01;
  const GyroEncoderResult r = estimate(o);
  EXPECT_NEAR(r.delay_s, o.dt_ge_s, kDelayTolS);
}

InnerEvent event(double rate, double stair, double stderr, double c) {
  InnerEvent e;
  e.kind = c == 1 ? "turn_round" : "stop";
  e.rate_dps = rate;
  e.stair_deg = stair;
  e.stair_stderr_deg = stderr;
  e.hysteresis_coeff = c;
  return e;
}

TEST(FitAcrossRates, StairThatDoesNotScaleWithRateIsNotLinear) {
  GyroEncoderResult r;
  for (double rate : {1.0, 6.0, 12.0}) {
    // Proportional up to 6 deg/s, then saturating.
    const double stair = 2 * std::min(rate, 6.0) * 3.5e-4;
    r.events.push_back(event(rate, stair, 5e-6, 1));
    r.events.push_back(event(rate, stair, 1e-5, 0));
  }
  fit_across_rates(r, GyroEncoderOptions{});
  EXPECT_TRUE(r.linearity_checked);
  EXPECT_FALSE(r.linear);
  EXPECT_LT(r.p_value, 1e-3);
}

TEST(FitAcrossRates, ProportionalStairsAreLinearWithTheirDelay) {
  GyroEncoderResult r;
  const double noise[] = {0.3, -0.8, 0.5, 1.1, -0.2, -0.6};
  int i = 0;
  for (double rate : {1.0, 6.0, 12.0}) {
    r.events.push_back(event(rate, 2 * rate * 3.5e-4 + 1e-4 + noise[i++] * 5e-6, 5e-6, 1));
    r.events.push_back(event(rate, 2 * rate * 3.5e-4 + noise[i++] * 1e-5, 1e-5, 0));
  }
  fit_across_rates(r, GyroEncoderOptions{});
  EXPECT_TRUE(r.linear);
  EXPECT_THAT(r.delay_s, IsWithinStdErrors(3.5e-4, r.stderr_s, 3));
  EXPECT_THAT(r.hysteresis_deg, IsWithinStdErrors(1e-4, r.hysteresis_stderr_deg, 3));
  EXPECT_TRUE(r.hysteresis_significant);
  EXPECT_EQ(r.dof, 4);
}

TEST(FitAcrossRates, OneRateOfTurnRoundsOnlyCannotSeparateHysteresis) {
  GyroEncoderResult r;
  r.events.push_back(event(6, 4.2e-3, 5e-6, 1));
  r.events.push_back(event(6, 4.2e-3, 5e-6, 1));
  fit_across_rates(r, GyroEncoderOptions{});
  EXPECT_FALSE(r.hysteresis_estimated);
  EXPECT_FALSE(r.linearity_checked);
  EXPECT_NEAR(r.delay_s, 3.5e-4, 1e-9);
}

}  // namespace
}  // namespace hilt::estimation
