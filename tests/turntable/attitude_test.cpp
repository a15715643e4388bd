// Attitude kinematics: the TT-MB-1 geometry checked against the ICD sentences one axis at a time,
// then for many random attitudes the axis angles composed back through the gimbals.
#include "turntable/attitude.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

#include "core/angles.hpp"
#include "turntable/limits.hpp"

namespace hilt::turntable {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kMatrixTol = 1e-12;
constexpr double kAngleTolDeg = 1e-9;

const Eigen::Vector3d kEast = Eigen::Vector3d::UnitX();
const Eigen::Vector3d kNorth = Eigen::Vector3d::UnitY();
const Eigen::Vector3d kUp = Eigen::Vector3d::UnitZ();

double angle_diff_deg(double a, double b) { return std::abs(wrap_180(a - b)); }

TEST(Attitude, AllAxesZeroIsLevelWithBodyYAlongTableZero) {
  const double a0 = 30.0;
  const Eigen::Matrix3d C = C_b_n_from_axes({0, 0, 0}, a0);
  EXPECT_NEAR((C * kUp - kUp).norm(), 0, kMatrixTol);  // plate level
  const Eigen::Vector3d y = C.col(1);
  EXPECT_NEAR(y.z(), 0, kMatrixTol);
  EXPECT_NEAR(std::atan2(y.x(), y.y()) / kDeg, a0, kAngleTolDeg);  // from north towards east
}

TEST(Attitude, OuterAxisIsClockwiseSeenFromAbove) {
  // +90 deg on the outer axis turns body y from north to east.
  const Eigen::Matrix3d C = C_b_n_from_axes({90, 0, 0}, 0);
  EXPECT_NEAR((C.col(1) - kEast).norm(), 0, kMatrixTol);
  EXPECT_NEAR((C.col(2) - kUp).norm(), 0, kMatrixTol);
}

TEST(Attitude, MiddleAxisPositiveRaisesBodyY) {
  const Eigen::Matrix3d C = C_b_n_from_axes({0, 30, 0}, 0);
  EXPECT_NEAR(std::asin(C(2, 1)) / kDeg, 30, kAngleTolDeg);
  EXPECT_NEAR((C.col(0) - kEast).norm(), 0, kMatrixTol);  // about body x
}

TEST(Attitude, InnerAxisIsRightHandedAboutBodyY) {
  // Right-handed +90 deg about y (north) takes body x (east) to down and body z (up) to east.
  const Eigen::Matrix3d C = C_b_n_from_axes({0, 0, 90}, 0);
  EXPECT_NEAR((C.col(0) + kUp).norm(), 0, kMatrixTol);
  EXPECT_NEAR((C.col(2) - kEast).norm(), 0, kMatrixTol);
  EXPECT_NEAR((C.col(1) - kNorth).norm(), 0, kMatrixTol);
}

TEST(Attitude, EnuIsTheIdentityForAnyTableZero) {
  for (double a0 : {0.0, 12.35, 90.0, 200.0, 359.9}) {
    const AxisAngles axes = axes_for_attitude(Attitude{}, a0);
    EXPECT_NEAR(axes[0], wrap_360(-a0), kAngleTolDeg) << a0;
    EXPECT_NEAR(angle_diff_deg(axes[1], 0), 0, kAngleTolDeg);
    EXPECT_NEAR(angle_diff_deg(axes[2], 0), 0, kAngleTolDeg);
    EXPECT_NEAR((C_b_n_from_axes(axes, a0) - Eigen::Matrix3d::Identity()).norm(), 0, kMatrixTol);
  }
}

TEST(Attitude, IcdHeadingPitchRollDefinitions) {
  const Attitude a{250.0, -35.0, 70.0};
  const Eigen::Matrix3d C = C_b_n_from_attitude(a);
  const Eigen::Vector3d y = C.col(1);
  // heading: north to the horizontal projection of body y, positive towards east
  EXPECT_NEAR(wrap_360(std::atan2(y.x(), y.y()) / kDeg), 250.0, kAngleTolDeg);
  // pitch: elevation of body y
  EXPECT_NEAR(std::asin(y.z()) / kDeg, -35.0, kAngleTolDeg);
  // roll: right-handed about body y from the level-x attitude
  const Eigen::Matrix3d level = C_b_n_from_attitude({250.0, -35.0, 0.0});
  const Eigen::Matrix3d roll_b = level.transpose() * C;  // rotation in the body frame
  const Eigen::AngleAxisd aa(roll_b);
  EXPECT_NEAR(aa.angle() / kDeg, 70.0, kAngleTolDeg);
  EXPECT_NEAR((aa.axis() - Eigen::Vector3d::UnitY()).norm(), 0, 1e-9);
}

TEST(Attitude, RandomAttitudesComposeBack) {
  std::mt19937_64 rng(20261212);
  std::uniform_real_distribution<double> heading(0, 360), pitch(-89.9, 89.9), roll(-180, 180),
      zero(-360, 360);
  for (int i = 0; i < 5000; ++i) {
    const Attitude want{heading(rng), pitch(rng), roll(rng)};
    const double a0 = zero(rng);
    const AxisAngles axes = axes_for_attitude(want, a0);
    for (double angle : axes) {
      EXPECT_GE(angle, 0.0);
      EXPECT_LT(angle, 360.0);
    }
    // The middle axis stays in the [-90, 90] branch.
    EXPECT_LE(std::abs(wrap_180(axes[1])), 90.0);
    const Eigen::Matrix3d got = C_b_n_from_axes(axes, a0);
    ASSERT_NEAR((got - C_b_n_from_attitude(want)).norm(), 0, kMatrixTol) << i;
    const Attitude back = attitude_for_axes(axes, a0);
    ASSERT_NEAR(angle_diff_deg(back.heading_deg, want.heading_deg), 0, kAngleTolDeg) << i;
    ASSERT_NEAR(back.pitch_deg, want.pitch_deg, kAngleTolDeg) << i;
    ASSERT_NEAR(angle_diff_deg(back.roll_deg, want.roll_deg), 0, kAngleTolDeg) << i;
  }
}

TEST(Attitude, RandomAxisAnglesRoundTripThroughAttitude) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> any(0, 360);
  for (int i = 0; i < 2000; ++i) {
    const AxisAngles axes{any(rng), any(rng), any(rng)};
    const Attitude a = attitude_for_axes(axes, 45.0);
    // Both gimbal solutions give the same body attitude.
    const AxisAngles again = axes_for_attitude(a, 45.0);
    ASSERT_NEAR((C_b_n_from_axes(again, 45.0) - C_b_n_from_axes(axes, 45.0)).norm(), 0, 1e-11);
  }
}

TEST(Attitude, GimbalLockStillReachesTheAttitude) {
  for (double pitch : {90.0, -90.0}) {
    const Attitude want{30.0, pitch, 40.0};
    const AxisAngles axes = axes_for_attitude(want, 10.0);
    EXPECT_NEAR((C_b_n_from_axes(axes, 10.0) - C_b_n_from_attitude(want)).norm(), 0, 1e-9);
    EXPECT_NEAR(angle_diff_deg(axes[2], 0), 0, kAngleTolDeg);  // roll folded into the outer axis
  }
}

}  // namespace
}  // namespace hilt::turntable
