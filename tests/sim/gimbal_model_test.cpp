#include "sim/gimbal_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hilt::sim {
namespace {

constexpr double kTimeTolS = 1e-9;
constexpr double kAngleTolDeg = 1e-9;

TEST(GimbalModel, DefaultSchemeTakes972SecondsPlusTheAccelerations) {
  GimbalModel g;
  const double end = g.start_scheme(SchemeParams{}, 10.0);
  // 16 inner moves of 60.12 s and 2 outer moves of 6.3 s.
  EXPECT_NEAR(end - 10.0, 16 * 60.12 + 2 * 6.3, kTimeTolS);
  EXPECT_EQ(g.step(9.999), 0);
  EXPECT_EQ(g.step(10.0), 1);
  EXPECT_EQ(g.step(10.0 + 8 * 60.12 - 0.001), 1);
  EXPECT_EQ(g.step(10.0 + 8 * 60.12 + 0.001), 2);
  EXPECT_EQ(g.step(10.0 + 8 * 60.12 + 6.3 + 0.001), 3);
  EXPECT_EQ(g.step(end - 0.001), 4);
  EXPECT_EQ(g.step(end), 0);
  EXPECT_TRUE(g.busy(end - 0.001));
  EXPECT_FALSE(g.busy(end));
}

TEST(GimbalModel, PassesTurnRoundsAndFlipsHaveTheScheduledShape) {
  GimbalModel g;
  g.start_scheme(SchemeParams{12.0, 1, 30.0, 180.0}, 0.0);
  const double pass = 30.24;
  EXPECT_NEAR(g.inner().at(pass).angle_deg, 360.0, kAngleTolDeg);  // end of the forward pass
  EXPECT_EQ(g.inner().at(pass).rate_dps, 0.0);                     // a turn-round through zero
  EXPECT_TRUE(g.moving(pass));                                     // accelerating there
  EXPECT_NEAR(g.inner().at(pass / 2).rate_dps, 12.0, 1e-12);
  EXPECT_NEAR(g.inner().at(1.5 * pass).rate_dps, -12.0, 1e-12);
  EXPECT_NEAR(g.inner().at(2 * pass).angle_deg, 0.0, kAngleTolDeg);
  EXPECT_NEAR(g.outer().at(2 * pass + 3.15).rate_dps, 30.0, 1e-12);
  EXPECT_NEAR(g.outer().at(2 * pass + 6.3).angle_deg, 180.0, kAngleTolDeg);
  EXPECT_EQ(g.outer().at(2 * pass + 6.3 + 10).angle_deg, 180.0);  // holds during step 3
  const double end = 4 * pass + 2 * 6.3;
  EXPECT_NEAR(g.outer().at(end).angle_deg, 0.0, kAngleTolDeg);
  EXPECT_FALSE(g.moving(end + 0.001));
  EXPECT_EQ(g.next_breakpoint_after(0.0), 12.0 / 50.0);
}

TEST(GimbalModel, StopDeceleratesAndReturnsToZeroTheShortestWay) {
  GimbalModel g;
  g.start_scheme(SchemeParams{6.0, 4, 30.0, 180.0}, 0.0);
  g.stop(40.0);  // inner at about 239 deg forward: decelerate, then +121 deg to 360
  EXPECT_EQ(g.step(40.0), 0);
  EXPECT_TRUE(g.busy(41.0));
  const double done = 100.0;
  EXPECT_FALSE(g.busy(done));
  EXPECT_NEAR(std::remainder(g.inner().at(done).angle_deg, 360.0), 0.0, kAngleTolDeg);
  EXPECT_GT(g.inner().at(done).angle_deg, 300.0);  // went on to 360 rather than back to 0
  EXPECT_NEAR(g.outer().at(done).angle_deg, 0.0, kAngleTolDeg);
  EXPECT_FALSE(g.moving(done));
}

}  // namespace
}  // namespace hilt::sim
