// The one rule for "a move is done": positions within tolerance of the targets and at rest for a
// dwell, never from the in-position bits; and the one fault check and its wording.
#include "turntable/in_position.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "turntable/faults.hpp"
#include "turntable/sim/sim_turntable.hpp"
#include "virtual_clock.hpp"

namespace hilt::turntable {
using namespace hilt::turntable_sim;  // the simulated controllers these tests drive
namespace {

using testing::limits_60;
using testing::VirtualClock;

using ::testing::HasSubstr;

constexpr InPositionRule kRule{};  // tolerance 0.002 deg, rest 0.01 deg/s, dwell 0.1 s

TurntableStatus at(double outer_deg, double outer_rate_dps = 0, bool in_position_bits = true) {
  TurntableStatus s;
  s.axes[0].position_deg = outer_deg;
  s.axes[0].rate_dps = outer_rate_dps;
  for (AxisStatus& a : s.axes) a.in_position = in_position_bits;
  s.all_in_position = in_position_bits;
  return s;
}

const AxisTargets kOuterTo30{30.0, kAnyPosition, kAnyPosition};

TEST(InPositionTracker, DoneOnlyAfterTheDwellAtTheTargetAndAtRest) {
  InPositionTracker t(kOuterTo30);
  EXPECT_FALSE(t.update(at(30.0), 0.00));
  EXPECT_FALSE(t.update(at(30.0), 0.05));
  EXPECT_TRUE(t.update(at(30.0), 0.10));  // the dwell has passed
  EXPECT_TRUE(t.done());
}

TEST(InPositionTracker, TheStatusBeforeTheExecuteDoesNotCount) {
  // Right after execute a controller still reports the old position, at rest, bits set.
  InPositionTracker t(kOuterTo30);
  for (double time = 0; time < 1.0; time += 0.05) EXPECT_FALSE(t.update(at(0.2), time));
}

TEST(InPositionTracker, AnOvershootThroughTheTargetRestartsTheDwell) {
  InPositionTracker t(kOuterTo30);
  EXPECT_FALSE(t.update(at(29.9995, 0.005), 0.00));  // within tolerance and slow: holding
  EXPECT_FALSE(t.update(at(30.0, 2.0), 0.05));       // passing through at 2 deg/s: not at rest
  EXPECT_FALSE(t.update(at(30.0), 0.10));            // the dwell starts again here
  EXPECT_FALSE(t.update(at(30.0), 0.15));
  EXPECT_TRUE(t.update(at(30.0), 0.20));
}

TEST(InPositionTracker, ToleranceWrapsAroundZeroAndBitsAreNotNeeded) {
  InPositionTracker t({0.0, kAnyPosition, kAnyPosition});
  EXPECT_TRUE(t.satisfied_by(at(359.999, 0, false)));  // 0.001 deg away across 0, no bits
  EXPECT_FALSE(t.satisfied_by(at(359.997)));           // 0.003 deg away
  EXPECT_FALSE(t.satisfied_by(at(0.0, kRule.rest_rate_dps * 2)));
  TurntableStatus other_axis_moving = at(0.0);
  other_axis_moving.axes[2].rate_dps = 5;  // an axis without a target must still be at rest
  EXPECT_FALSE(t.satisfied_by(other_axis_moving));
}

TEST(WaitInPosition, SimulatedTableArrivesAfterTheProfileAndTheDwell) {
  VirtualClock clock;
  SimTurntable tt(clock, limits_60(), 0.0);
  tt.enable();
  tt.move_to(Axis::kOuter, 180, 10, 10);  // two 1 s ramps and 17 s of cruise
  int reads = 0;
  InPositionWait wait;
  wait.on_status = [&](const TurntableStatus&) { ++reads; };
  ASSERT_TRUE(wait_in_position(tt, clock, {180, kAnyPosition, kAnyPosition}, 60, wait));
  // The profile ends at 19 s; the first read at rest is at most one poll later, then the dwell.
  EXPECT_GE(clock.now_s(), 19.0 + kRule.dwell_s - 1e-9);
  EXPECT_LE(clock.now_s(), 19.0 + kRule.dwell_s + wait.poll_s + 1e-9);
  EXPECT_EQ(reads, static_cast<int>(std::lround(clock.now_s() / wait.poll_s)) + 1);
  EXPECT_NEAR(tt.status().axes[0].position_deg, 180, 1e-9);
}

TEST(WaitInPosition, TimesOutWithFalseAndAFaultThrowsInTheOneWording) {
  VirtualClock clock;
  SimTurntable tt(clock, limits_60(), 0.0);
  tt.enable();
  tt.move_to(Axis::kOuter, 90, 10, 10);
  EXPECT_FALSE(wait_in_position(tt, clock, {90, kAnyPosition, kAnyPosition}, 1.0));
  EXPECT_NEAR(clock.now_s(), 1.0, 0.051);
  tt.set_emergency_stop(true);
  try {
    wait_in_position(tt, clock, {90, kAnyPosition, kAnyPosition}, 60);
    FAIL() << "no FaultError";
  } catch (const FaultError& e) {
    EXPECT_STREQ(e.what(), "wait in position: emergency stop active");
  }
}

TEST(FaultCheck, OneWordingForEveryFault) {
  TurntableStatus s;
  EXPECT_EQ(fault_description(s), "");
  EXPECT_NO_THROW(check_no_fault(s, "move"));
  s.fault = true;
  s.fault_code = 7;
  s.fault_name = "watchdog expired";
  EXPECT_EQ(fault_description(s), "controller fault 7 (watchdog expired)");
  s.fault_name.clear();  // a code the station's map does not name
  EXPECT_EQ(fault_description(s), "controller fault 7");
  s.emergency_stop = true;  // named first: it also latches a fault
  EXPECT_EQ(fault_description(s), "emergency stop active");
  try {
    check_no_fault(s, "turntable");
    FAIL();
  } catch (const FaultError& e) {
    EXPECT_STREQ(e.what(), "turntable: emergency stop active");
  }
}

}  // namespace
}  // namespace hilt::turntable
