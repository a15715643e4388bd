// SimTurntable on the sim model in virtual time: a wait on the rig clock advances the world, the
// same safety rules as the Modbus backend apply, and the attitude reaches the model's geometry.
#include "turntable/sim/sim_turntable.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "sim/turntable_model.hpp"
#include "turntable/attitude.hpp"
#include "turntable/in_position.hpp"
#include "virtual_clock.hpp"

namespace hilt::turntable {
using namespace hilt::turntable_sim;  // the simulated controllers these tests drive
namespace {

using testing::limits_60;
using testing::VirtualClock;

using ::testing::HasSubstr;
constexpr double kAngleTolDeg = 1e-9;

TEST(SimTurntable, MovesInVirtualTimeOnTheWorldsModel) {
  VirtualClock clock;
  sim::TurntableModel model(sim::TurntableModel::reference_limits(), 15.0);
  SimTurntable tt(model, clock, limits_60());
  tt.enable();
  tt.move_to(Axis::kOuter, 180, 10, 10);  // 18 s + 1 s of ramps
  EXPECT_FALSE(tt.status().all_in_position);
  ASSERT_TRUE(wait_in_position(tt, clock, {180, kAnyPosition, kAnyPosition}, 60));
  // The wait advanced the world: the 19 s profile, then the 0.1 s dwell, polling at 50 ms.
  EXPECT_NEAR(clock.now_s(), 19.1, 0.06);
  EXPECT_NEAR(tt.status().axes[0].position_deg, 180, kAngleTolDeg);
  EXPECT_NEAR(model.axis(0, clock.now_s()).angle_deg, 180, kAngleTolDeg);
  // A too short wait gives false, not an exception.
  tt.move_to(Axis::kOuter, 0, 10, 10);
  EXPECT_FALSE(wait_in_position(tt, clock, {0, kAnyPosition, kAnyPosition}, 1.0));
}

TEST(SimTurntable, SetAttitudeReachesTheModelsGeometry) {
  VirtualClock clock;
  sim::TurntableModel model(sim::TurntableModel::reference_limits(), 42.0);
  SimTurntable tt(model, clock, limits_60());
  tt.enable();
  MoveProfile p;
  p.max_rate_dps = {60, 60, 60};
  p.accel_dps2 = {100, 100, 100};
  for (const Attitude a : {Attitude{0, 0, 0}, Attitude{123, 45, -60}, Attitude{300, -80, 179}}) {
    ASSERT_TRUE(wait_in_position(tt, clock, set_attitude(tt, a, 42.0, p), 60));
    EXPECT_NEAR((model.C_b_n(clock.now_s()) - C_b_n_from_attitude(a)).norm(), 0, 1e-9);
  }
}

TEST(SimTurntable, LimitsEnableAndEmergencyStop) {
  VirtualClock clock;
  SimTurntable tt(clock, limits_60(), 0.0);
  EXPECT_THROW(tt.move_to(Axis::kInner, 10, 10, 10), Error);  // not enabled
  tt.enable();
  EXPECT_THROW(tt.move_to(Axis::kInner, 10, 61, 10), LimitError);
  EXPECT_THROW(tt.set_rate(Axis::kInner, -61, 10), LimitError);
  EXPECT_THROW(tt.move_axes({0, 0, 0}, {10, 10, 10}, {10, 101, 10}), LimitError);
  EXPECT_EQ(tt.model().axis(2, clock.now_s()).rate_dps, 0);  // nothing commanded
  tt.set_rate(Axis::kInner, 12, 50);
  clock.sleep_for(1);
  EXPECT_NEAR(tt.status().axes[2].rate_dps, 12, 1e-9);
  tt.set_emergency_stop(true);
  EXPECT_FALSE(tt.enabled());
  clock.sleep_for(1);
  EXPECT_EQ(tt.status().axes[2].rate_dps, 0);
  EXPECT_EQ(tt.status().fault_code, 3);
  try {
    tt.enable();
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("emergency stop"));
  }
  EXPECT_THROW(tt.clear_fault(), Error);
  tt.set_emergency_stop(false);
  tt.clear_fault();
  tt.enable();
  EXPECT_TRUE(tt.status().remote_enabled);
}

}  // namespace
}  // namespace hilt::turntable
