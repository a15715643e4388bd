#include "sim/axis_profile.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"

namespace hilt::sim {
namespace {

constexpr double kAngleTolDeg = 1e-9;
constexpr double kTimeTolS = 1e-12;

TEST(AxisProfile, TrapezoidMatchesTheReferenceTiming) {
  // 360 deg at 6 deg/s with 50 deg/s^2: 0.12 s ramps, 59.88 s cruise, 60.12 s in all.
  AxisProfile p(0.0);
  p.move_by(10.0, 360.0, 6.0, 50.0);
  EXPECT_NEAR(p.end_of_motion_s(), 70.12, kTimeTolS);
  EXPECT_NEAR(p.at(10.12).rate_dps, 6.0, 1e-12);
  EXPECT_NEAR(p.at(10.12).angle_deg, 0.5 * 50 * 0.12 * 0.12, kAngleTolDeg);
  EXPECT_NEAR(p.at(40.0).rate_dps, 6.0, 1e-12);
  EXPECT_NEAR(p.at(40.0).angle_deg, 0.36 + 6.0 * (40.0 - 10.12), kAngleTolDeg);
  EXPECT_DOUBLE_EQ(p.at(70.12).angle_deg, 360.0);
  EXPECT_EQ(p.at(80.0).rate_dps, 0.0);
  EXPECT_NEAR(p.at(70.06).rate_dps, 3.0, 1e-9);  // half-way down the ramp
  EXPECT_EQ(p.at(5.0).angle_deg, 0.0);
  EXPECT_NEAR(p.next_breakpoint_after(10.0), 10.12, kTimeTolS);
  EXPECT_TRUE(p.at_rest_during(0.0, 9.999));
  EXPECT_FALSE(p.at_rest_during(9.0, 10.001));
  EXPECT_TRUE(p.at_rest_during(70.13, 100.0));
}

TEST(AxisProfile, ShortMoveIsTriangular) {
  AxisProfile p(10.0);
  p.move_by(0.0, -1.0, 100.0, 100.0);  // never reaches 100 deg/s: peak 10 deg/s at 0.1 s
  EXPECT_NEAR(p.end_of_motion_s(), 0.2, kTimeTolS);
  EXPECT_NEAR(p.at(0.1).rate_dps, -10.0, 1e-9);
  EXPECT_NEAR(p.at(0.1).angle_deg, 9.5, kAngleTolDeg);
  EXPECT_DOUBLE_EQ(p.at(1.0).angle_deg, 9.0);
}

TEST(AxisProfile, RateModeRampsAndStopDecelerates) {
  AxisProfile p(0.0);
  p.set_rate(1.0, 20.0, 10.0);  // 2 s ramp, 20 deg on the way
  EXPECT_NEAR(p.at(3.0).angle_deg, 20.0, kAngleTolDeg);
  EXPECT_NEAR(p.at(4.0).angle_deg, 40.0, kAngleTolDeg);
  EXPECT_TRUE(std::isinf(p.end_of_motion_s()));
  p.stop(4.0, 5.0);  // 4 s to rest, 40 deg on the way
  EXPECT_NEAR(p.end_of_motion_s(), 8.0, kTimeTolS);
  EXPECT_NEAR(p.at(100.0).angle_deg, 80.0, kAngleTolDeg);
  EXPECT_EQ(p.at(100.0).rate_dps, 0.0);
  // History before the command is still exact.
  EXPECT_NEAR(p.at(2.0).angle_deg, 5.0, kAngleTolDeg);
}

TEST(AxisProfile, MoveWhileMovingStopsFirstThenReachesTheTarget) {
  AxisProfile p(0.0);
  p.set_rate(0.0, 10.0, 10.0);        // 1 s ramp, at 5 deg at t = 1
  p.move_by(2.0, -15.0, 10.0, 10.0);  // at 15 deg at t = 2: stop (1 s, +5 deg), then back
  EXPECT_NEAR(p.at(3.0).angle_deg, 20.0, kAngleTolDeg);
  EXPECT_EQ(p.at(3.0).rate_dps, 0.0);
  EXPECT_DOUBLE_EQ(p.at(100.0).angle_deg, 0.0);
}

TEST(AxisProfile, AppendedMovesFollowWithoutDwell) {
  AxisProfile p(0.0);
  p.move_by(0.0, 0.0, 1.0, 1.0);  // sets a start time
  const double t1 = p.append_move(360.0, 12.0, 50.0);
  const double t2 = p.append_move(-360.0, 12.0, 50.0);
  EXPECT_NEAR(t1, 30.24, kTimeTolS);
  EXPECT_NEAR(t2, 60.48, kTimeTolS);
  EXPECT_EQ(p.at(t1).rate_dps, 0.0);  // a turn-round passes through zero rate
  EXPECT_DOUBLE_EQ(p.at(t2 + 1).angle_deg, 0.0);
  EXPECT_THROW(p.move_by(0.0, 1.0, 0.0, 1.0), InputError);
  EXPECT_THROW(p.set_rate(0.0, 1.0, -1.0), InputError);
}

TEST(AxisProfile, ForgettingHistoryKeepsThePresent) {
  AxisProfile p(0.0);
  for (int i = 0; i < 10; ++i) p.move_by(i * 10.0, 5.0, 10.0, 10.0);
  const ProfileSample before = p.at(95.0);
  p.forget_before(90.0);
  EXPECT_LE(p.segments().size(), 5u);
  EXPECT_DOUBLE_EQ(p.at(95.0).angle_deg, before.angle_deg);
  EXPECT_DOUBLE_EQ(p.at(200.0).angle_deg, 50.0);
}

}  // namespace
}  // namespace hilt::sim
