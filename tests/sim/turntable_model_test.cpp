#include "sim/turntable_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/angles.hpp"
#include "core/error.hpp"
#include "sim/rotations.hpp"

namespace hilt::sim {
namespace {

constexpr double kDirTol = 1e-12;
constexpr double kAngleTolDeg = 1e-9;
constexpr double kRateTolRps = 1e-7;  // central differences at h = 1e-5 s

// Heading of body y in ENU, degrees in [0, 360).
double heading_deg(const Eigen::Matrix3d& C_b_n) {
  const Eigen::Vector3d y = C_b_n.col(1);
  return wrap_360(std::atan2(y.x(), y.y()) * kRadToDeg);
}

void run_to(TurntableModel& tt, int axis, double deg) { tt.move_to(axis, deg, 100.0, 100.0, 0.0); }

TEST(TurntableModel, AllZeroIsLevelWithBodyYAlongTheZeroAzimuth) {
  TurntableModel tt_ref;  // reference limits
  EXPECT_TRUE(tt_ref.C_b_n(0.0).isApprox(Eigen::Matrix3d::Identity(), kDirTol));
  TurntableModel rotated(TurntableModel::reference_limits(), 30.0);
  EXPECT_NEAR(heading_deg(rotated.C_b_n(0.0)), 30.0, kAngleTolDeg);
  EXPECT_NEAR(rotated.C_b_n(0.0)(2, 2), 1.0, kDirTol);  // plate level
}

TEST(TurntableModel, OuterNinetyPutsBodyYEast) {
  TurntableModel tt;
  run_to(tt, TurntableModel::kOuter, 90.0);
  const Eigen::Matrix3d C = tt.C_b_n(10.0);
  EXPECT_TRUE((C * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitX(), kDirTol));
  // Clockwise seen from above: body x (right) now points south.
  EXPECT_TRUE((C * Eigen::Vector3d::UnitX()).isApprox(-Eigen::Vector3d::UnitY(), kDirTol));
}

TEST(TurntableModel, HeadingIsZeroAzimuthPlusOuter) {
  TurntableModel tt(TurntableModel::reference_limits(), 123.0);
  run_to(tt, TurntableModel::kOuter, 300.0);
  EXPECT_NEAR(heading_deg(tt.C_b_n(10.0)), wrap_360(123.0 + 300.0), 1e-9);
}

TEST(TurntableModel, MiddleRaisesBodyYAndInnerIsRightHandedAboutY) {
  TurntableModel tt;
  run_to(tt, TurntableModel::kMiddle, 10.0);
  const Eigen::Vector3d y = tt.C_b_n(10.0) * Eigen::Vector3d::UnitY();
  EXPECT_NEAR(y.z(), std::sin(10.0 * kDegToRad), kDirTol);
  EXPECT_NEAR(y.x(), 0.0, kDirTol);

  TurntableModel roll;
  run_to(roll, TurntableModel::kInner, 20.0);
  const Eigen::Matrix3d C = roll.C_b_n(10.0);
  // Right-handed about y: body x goes down, body z goes towards +x (east).
  EXPECT_NEAR((C * Eigen::Vector3d::UnitX()).z(), -std::sin(20.0 * kDegToRad), kDirTol);
  EXPECT_NEAR((C * Eigen::Vector3d::UnitZ()).x(), std::sin(20.0 * kDegToRad), kDirTol);
  EXPECT_TRUE((C * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitY(), kDirTol));
}

TEST(TurntableModel, ComposedRotationsMatchTheGimbalChain) {
  TurntableModel tt(TurntableModel::reference_limits(), 15.0);
  run_to(tt, TurntableModel::kOuter, 40.0);
  run_to(tt, TurntableModel::kMiddle, 25.0);
  run_to(tt, TurntableModel::kInner, 350.0);
  const Eigen::Matrix3d C = tt.C_b_n(20.0);
  // Outer carries middle carries inner: heading, then pitch about the turned x, then roll.
  const double h = (15.0 + 40.0) * kDegToRad, p = 25.0 * kDegToRad, r = -10.0 * kDegToRad;
  const Eigen::Vector3d y_expected(std::sin(h) * std::cos(p), std::cos(h) * std::cos(p),
                                   std::sin(p));
  EXPECT_TRUE((C * Eigen::Vector3d::UnitY()).isApprox(y_expected, kDirTol));
  EXPECT_NEAR(heading_deg(C), 55.0, kAngleTolDeg);
  // Roll from the matrix: atan2(-C(U,x), C(U,z)).
  EXPECT_NEAR(std::atan2(-C(2, 0), C(2, 2)), r, 1e-12);
  EXPECT_NEAR((C.transpose() * C - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-14);
}

TEST(TurntableModel, BodyRateMatchesTheDerivativeOfTheAttitude) {
  TurntableModel tt(TurntableModel::reference_limits(), 10.0);
  tt.set_rate(TurntableModel::kOuter, 30.0, 100.0, 0.0);
  tt.set_rate(TurntableModel::kMiddle, -12.0, 50.0, 0.0);
  tt.set_rate(TurntableModel::kInner, 45.0, 200.0, 0.0);
  for (double t : {0.1, 0.5, 2.0, 7.3}) {
    const double h = 1e-5;
    const Eigen::Matrix3d dC = (tt.C_b_n(t + h) - tt.C_b_n(t - h)) / (2 * h);
    const Eigen::Matrix3d W = tt.C_b_n(t).transpose() * dC;  // = [w_nb_b x]
    const Eigen::Vector3d w_numeric(W(2, 1), W(0, 2), W(1, 0));
    EXPECT_LT((w_numeric - tt.w_nb_b(t)).norm(), kRateTolRps) << "t = " << t;
  }
  // Pure outer rotation at +30 deg/s (clockwise) is -30 deg/s about body z.
  TurntableModel outer_only;
  outer_only.set_rate(TurntableModel::kOuter, 30.0, 100.0, 0.0);
  EXPECT_NEAR(outer_only.w_nb_b(5.0).z(), -30.0 * kDegToRad, 1e-12);
}

TEST(TurntableModel, MovesTheShortestWayAndReportsInPosition) {
  TurntableModel tt;
  tt.move_to(TurntableModel::kOuter, 350.0, 10.0, 10.0, 0.0);  // -10 deg: 1 s ramps + 0 cruise
  AxisState s = tt.axis(TurntableModel::kOuter, 0.5);
  EXPECT_TRUE(s.moving);
  EXPECT_FALSE(s.in_position);
  EXPECT_LT(s.rate_dps, 0.0);
  s = tt.axis(TurntableModel::kOuter, 5.0);
  EXPECT_NEAR(s.angle_deg, 350.0, kAngleTolDeg);
  EXPECT_TRUE(s.in_position);
  EXPECT_FALSE(s.moving);
  tt.move_to(TurntableModel::kOuter, 10.0, 10.0, 10.0, 5.0);  // +20 deg across zero
  EXPECT_GT(tt.axis(TurntableModel::kOuter, 5.5).rate_dps, 0.0);
  EXPECT_NEAR(tt.axis(TurntableModel::kOuter, 50.0).angle_deg, 10.0, kAngleTolDeg);
  EXPECT_TRUE(tt.all_in_position(50.0));
  EXPECT_FALSE(tt.any_moving(50.0));
  // A target given as 370 is 10 modulo 360.
  tt.move_to(TurntableModel::kMiddle, 370.0, 10.0, 10.0, 50.0);
  EXPECT_NEAR(tt.axis(TurntableModel::kMiddle, 100.0).angle_deg, 10.0, kAngleTolDeg);
}

TEST(TurntableModel, RateModeAndStopAll) {
  TurntableModel tt;
  tt.set_rate(TurntableModel::kInner, -100.0, 1000.0, 0.0);
  AxisState s = tt.axis(TurntableModel::kInner, 1.0);
  EXPECT_EQ(s.mode, AxisMode::kRate);
  EXPECT_NEAR(s.rate_dps, -100.0, 1e-12);
  EXPECT_FALSE(s.in_position);
  EXPECT_TRUE(s.moving);
  tt.stop_all(1.0);  // decelerates at the last commanded 1000 deg/s^2: 0.1 s
  EXPECT_TRUE(tt.axis(TurntableModel::kInner, 1.05).moving);
  s = tt.axis(TurntableModel::kInner, 1.2);
  EXPECT_FALSE(s.moving);
  EXPECT_TRUE(s.in_position);
  EXPECT_EQ(s.mode, AxisMode::kPosition);
  EXPECT_NEAR(s.angle_deg, wrap_360(-5.0 - 90.0 - 5.0), 1e-9);  // ramp, cruise, stop
}

TEST(TurntableModel, LimitsAndBadAxesAreRefused) {
  TurntableModel tt;
  EXPECT_THROW(tt.move_to(0, 10.0, 401.0, 100.0, 0.0), InputError);
  EXPECT_THROW(tt.move_to(1, 10.0, 100.0, 301.0, 0.0), InputError);
  EXPECT_THROW(tt.set_rate(2, 501.0, 100.0, 0.0), InputError);
  EXPECT_THROW(tt.set_rate(2, 10.0, 0.0, 0.0), InputError);
  EXPECT_THROW(tt.move_to(3, 10.0, 10.0, 10.0, 0.0), InputError);
  EXPECT_THROW(tt.axis(-1, 0.0), InputError);
  EXPECT_THROW(tt.move_to(0, std::nan(""), 10.0, 10.0, 0.0), InputError);
  EXPECT_TRUE(tt.all_in_position(0.0));  // nothing moved
  try {
    tt.move_to(0, 10.0, 401.0, 100.0, 0.0);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("outer"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hilt::sim
