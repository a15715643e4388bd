#include "estimation/gyro_accel.hpp"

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
    6e-6;  // docs/estimation.md bar: |error of dt_ga| <= 6 us (multi-rate)
constexpr double kMaxStderrS =
    2.5e-6;  // docs/estimation.md bar: stated standard error at most 2.5 us
constexpr double kMicroG = 9.80665e-6;

SyntheticOptions grade() {
  SyntheticOptions o;
  o.vrw_mps_rts = 5 * kMicroG;  // 5 ug/sqrt(Hz)
  o.accel_bias_mps2[0] = 20 * kMicroG;
  o.accel_bias_mps2[1] = -20 * kMicroG;
  o.accel_bias_mps2[2] = -20 * kMicroG;
  o.schuler_amplitude_mps = 0.05;
  o.seed = 21;
  return o;
}

GyroAccelResult estimate(const SyntheticOptions& o) {
  const CaptureSeries series =
      series_from_samples(testing::to_samples(SyntheticCapture(o).frames()));
  const Segmentation seg = segment(series);
  std::string reason;
  auto r = estimate_gyro_accel(series, seg, GyroAccelOptions{}, reason);
  if (!r) ADD_FAILURE() << reason;
  return r.value_or(GyroAccelResult{});
}

TEST(GyroAccel, GradeFlipsOfBothDirectionsMeetTheBarsAndFindTheBias) {
  const SyntheticOptions o = grade();
  const GyroAccelResult r = estimate(o);
  ASSERT_EQ(r.flips.size(), 6u);
  EXPECT_NEAR(r.delay_s, o.dt_ga_s, kDelayTolS);
  EXPECT_LE(r.stderr_s, kMaxStderrS);
  EXPECT_TRUE(r.bias_estimated);
  EXPECT_THAT(r.accel_bias_mps2,
              IsWithinStdErrors(o.accel_bias_mps2[2], r.accel_bias_stderr_mps2, 3));
  EXPECT_TRUE(r.consistency_checked);
  EXPECT_TRUE(r.consistent) << r.chi2;
  for (const FlipEvent& f : r.flips) {
    // dv = g dt_ga dtheta along x_b horizontal, + the bias term 2 b_z / w.
    const double expected = o.gravity_mps2 * o.dt_ga_s * f.angle_deg * std::numbers::pi / 180 +
                            2 * o.accel_bias_mps2[2] / (30 * std::numbers::pi / 180);
    EXPECT_THAT(f.stair_mps, IsWithinStdErrors(expected, f.stderr_mps, 4));
    EXPECT_NEAR(f.bias_coeff_z_s, 2 / (30 * std::numbers::pi / 180), 0.05);
  }
}

TEST(GyroAccel, WorksAtAnyTableHeading) {
  SyntheticOptions o = grade();
  o.heading_deg = 37;
  o.dt_ga_s = -1.7e-3;
  const GyroAccelResult r = estimate(o);
  EXPECT_NEAR(r.delay_s, o.dt_ga_s, kDelayTolS);
  ASSERT_FALSE(r.flips.empty());
  EXPECT_NEAR(r.flips[0].direction_east, std::cos(37 * std::numbers::pi / 180), 1e-3);
  EXPECT_NEAR(r.flips[0].direction_north, -std::sin(37 * std::numbers::pi / 180), 1e-3);
}

TEST(GyroAccel, OnePairIsNotCheckedForConsistency) {
  SyntheticOptions o = grade();
  o.rates_dps = {6};
  o.cycles = 4;
  const GyroAccelResult r = estimate(o);
  ASSERT_EQ(r.flips.size(), 2u);
  EXPECT_FALSE(r.consistency_checked);
  EXPECT_NEAR(r.delay_s, o.dt_ga_s, 12e-6);  // docs/estimation.md bar: one rate only
}

TEST(GyroAccel, IdealFlipsGiveThePapersStep) {
  SyntheticOptions o;
  o.rates_dps = {6};
  o.steps_3_4 = false;
  const GyroAccelResult r = estimate(o);
  ASSERT_EQ(r.flips.size(), 1u);
  EXPECT_NEAR(r.flips[0].stair_mps, 0.016012076146068196, 0.016 * 0.02);
  EXPECT_FALSE(r.bias_estimated);
}

TEST(FitFlips, FlipsOfOneKindCannotSeparateTheBias) {
  GyroAccelResult r;
  for (int i = 0; i < 3; ++i) {
    FlipEvent f;
    f.gain_mps_per_s = 30.79;
    f.bias_coeff_z_s = 3.82;
    f.stair_mps = 0.016 + 1e-4 * (i - 1);
    f.stderr_mps = 1e-4;
    r.flips.push_back(f);
  }
  fit_flips(r, GyroAccelOptions{});
  EXPECT_FALSE(r.bias_estimated);
  EXPECT_NEAR(r.delay_s, 0.016 / 30.79, 1e-9);
  EXPECT_TRUE(r.consistency_checked);
}

TEST(FitFlips, InconsistentFlipsAreReported) {
  GyroAccelResult r;
  const double stairs[] = {0.016, -0.016, 0.019, -0.013};
  for (int i = 0; i < 4; ++i) {
    FlipEvent f;
    f.gain_mps_per_s = i % 2 == 0 ? 30.79 : -30.79;
    f.bias_coeff_z_s = 3.82;
    f.stair_mps = stairs[i];
    f.stderr_mps = 1e-4;
    r.flips.push_back(f);
  }
  fit_flips(r, GyroAccelOptions{});
  EXPECT_TRUE(r.consistency_checked);
  EXPECT_FALSE(r.consistent);
}

}  // namespace
}  // namespace hilt::estimation
