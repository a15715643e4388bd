// ModbusTurntable survives the simulated controller's fault drills (ControllerDrills) over real
// loopback TCP and RTU over a pseudo-terminal pair: a move is done only at its target, late and
// lost replies are never taken for another request's, busy is asked again, a failing enable and a
// silent (half-open) controller are errors within seconds.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <unistd.h>

#include <chrono>
#include <cmath>

#include "served_table.hpp"
#include "tests/support/eventually.hpp"
#include "turntable/in_position.hpp"
#include "turntable/modbus_turntable.hpp"

namespace hilt::turntable {
using namespace hilt::turntable_sim;  // the simulated controllers these tests drive
namespace {

using hilt::testing::eventually;
using testing::generous_limits;
using ::testing::HasSubstr;
using testing::seconds_since;
using testing::ServedTable;
using namespace std::chrono_literals;

constexpr double kAngleTolDeg = 2e-3;  // f32 on the wire + the in-position window
constexpr double kWaitS = 10.0;
constexpr double kHalfOpenDetectMaxS = 3.0;  // docs/turntable.md's bound

double angle_error(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 360.0);
  return std::min(d, 360.0 - d);
}

TurntableServerOptions with_drills(const ControllerDrills& d) {
  TurntableServerOptions o;
  o.drills = d;
  return o;
}

ModbusOptions client_of(const ServedTable& table) {
  ModbusOptions o = table.client_options();
  o.limits = generous_limits();
  return o;
}

// Moves the three axes to 10, 20, 30 deg and waits by the one move-done rule.
void move_to_10_20_30(ModbusTurntable& tt) {
  SteadyClock clock;
  tt.move_axes({10, 20, 30}, {50, 50, 50}, {100, 100, 100});
  ASSERT_TRUE(wait_in_position(tt, clock, {10, 20, 30}, kWaitS));
}

TEST(ControllerDrills, WithAScanAndARingDownAMoveIsDoneOnlyAtItsTarget) {
  ControllerDrills d;
  d.scan_s = 0.01;
  d.settle_s = 0.3;
  d.overshoot_deg = 0.05;
  ServedTable table(with_drills(d));
  ModbusTurntable tt(client_of(table));
  tt.connect();
  tt.enable();
  SteadyClock clock;
  for (double target : {37.5, 90.0, 0.5}) {
    tt.move_to(Axis::kInner, target, 20, 100);
    ASSERT_TRUE(wait_in_position(tt, clock, {kAnyPosition, kAnyPosition, target}, kWaitS));
    // The table itself (not only its registers) stands at the target when hilt says "done".
    EXPECT_LT(angle_error(table.axis(2).angle_deg, target), kAngleTolDeg) << target;
    EXPECT_FALSE(table.axis(2).moving) << target;
    EXPECT_LT(angle_error(tt.status().axes[2].position_deg, target), kAngleTolDeg) << target;
  }
  tt.disable();
}

// A late reply comes past the response timeout: every status read either fails or gives each axis
// its own position (the three axis blocks have the same size). The client waits 0.2 s and the late
// replies come 0.35 s late (the drill's 0.8 s past the default 0.5 s, in proportion): the same
// race in half the wall time (RTU 16.5 s before, 8 s), as each late reply costs a response timeout
// and a resynchronisation.
constexpr double kLateTimeoutS = 0.2, kLateS = 0.35;
void expect_no_stale_status(ModbusTurntable& tt, int reads) {
  int wrong = 0, good = 0;
  for (int i = 0; i < reads; ++i) {
    try {
      const TurntableStatus s = tt.status();
      const bool ok = angle_error(s.axes[0].position_deg, 10) < kAngleTolDeg &&
                      angle_error(s.axes[1].position_deg, 20) < kAngleTolDeg &&
                      angle_error(s.axes[2].position_deg, 30) < kAngleTolDeg;
      ok ? ++good : ++wrong;
    } catch (const Error&) {  // a read that gave up is an error, never a wrong value
    }
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_GE(good, reads / 2);
}

TEST(ControllerDrills, LateTcpRepliesAreNeverTakenForTheNextRequest) {
  ServedTable table;
  {
    ModbusTurntable tt(client_of(table));
    tt.connect();
    tt.enable();
    move_to_10_20_30(tt);
    tt.disable();
  }
  ControllerDrills d;
  d.late_every = 5;
  d.late_s = kLateS;
  table.server().set_drills_for_test(d);
  ModbusOptions o = client_of(table);
  o.response_timeout_s = kLateTimeoutS;
  ModbusTurntable tt(o);
  expect_no_stale_status(tt, 6);
}

TEST(ControllerDrills, LateRtuRepliesAreDrainedNotTakenForTheNextRequest) {
  int master = -1, slave = -1;
  char name[256] = {};
  ASSERT_EQ(openpty(&master, &slave, name, nullptr, nullptr), 0);
  sim::TurntableModel model;
  const auto start = std::chrono::steady_clock::now();
  auto model_time = [&] { return 10.0 * seconds_since(start); };
  TurntableServer server(model, model_time);
  server.start_rtu(master);
  ModbusOptions o;
  o.endpoint.transport = ModbusTransport::kRtu;
  o.endpoint.device = name;
  o.endpoint.baud = 115200;
  o.limits = generous_limits();
  o.foreign_master_watch_s = testing::kQuickWatchS;
  {
    ModbusTurntable tt(o);
    tt.connect();
    tt.enable();
    move_to_10_20_30(tt);
    tt.disable();
  }
  ControllerDrills d;
  d.late_every = 4;  // one read in four answered late
  d.late_s = kLateS;
  server.set_drills_for_test(d);
  o.response_timeout_s = kLateTimeoutS;
  {
    ModbusTurntable tt(o);
    expect_no_stale_status(tt, 5);
  }
  server.stop();
  close(slave);
  close(master);
}

TEST(ControllerDrills, AWriteWhoseReplyWasLostIsRepeatedSafely) {
  ControllerDrills d;
  d.lose_write_reply_every = 3;
  ServedTable table(with_drills(d));
  ModbusOptions o = client_of(table);
  o.response_timeout_s = 0.2;
  ModbusTurntable tt(o);
  tt.connect();
  tt.enable();
  SteadyClock clock;
  tt.move_to(Axis::kInner, 90, 50, 100);
  ASSERT_TRUE(wait_in_position(tt, clock, {kAnyPosition, kAnyPosition, 90}, kWaitS));
  EXPECT_LT(angle_error(table.axis(2).angle_deg, 90), kAngleTolDeg);
  tt.move_to(Axis::kInner, 100, 50, 100);  // an absolute target: executing it twice is harmless
  ASSERT_TRUE(wait_in_position(tt, clock, {kAnyPosition, kAnyPosition, 100}, kWaitS));
  EXPECT_LT(angle_error(table.axis(2).angle_deg, 100), kAngleTolDeg);
  tt.disable();
}

TEST(ControllerDrills, BusyIsAskedAgainAndAFailingEnableIsAClearError) {
  ControllerDrills busy;
  busy.busy_count = 3;
  ServedTable a(with_drills(busy));
  ModbusTurntable ta(client_of(a));
  ta.connect();
  ta.enable();  // three "busy" answers, then enabled
  EXPECT_TRUE(a.server().remote_enabled());
  ta.disable();

  ControllerDrills failing;
  failing.enable_fails = true;
  ServedTable b(with_drills(failing));
  ModbusTurntable tb(client_of(b));
  tb.connect();
  try {
    tb.enable();
    FAIL() << "a failing enable went unnoticed";
  } catch (const ModbusError& e) {
    EXPECT_EQ(e.exception_code(), 4);
    EXPECT_THAT(e.what(), HasSubstr("server device failure (Modbus exception 4)"));
    EXPECT_THAT(e.what(), HasSubstr("register 3"));
  }
  EXPECT_FALSE(b.server().remote_enabled());
}

TEST(ControllerDrills, AHalfOpenControllerIsAnErrorWithinThreeSeconds) {
  ControllerDrills d;
  d.half_open_at_s = 1.0;  // model time: 0.1 s of wall time at 10x
  d.reboot_s = 30;         // silent for the whole test
  ServedTable table(with_drills(d));
  ModbusTurntable tt(client_of(table));
  tt.connect();
  ASSERT_TRUE(eventually([&] { return table.server().reboots() == 1; }));
  const auto t0 = std::chrono::steady_clock::now();
  try {
    for (int i = 0; i < 100; ++i) tt.status();
    FAIL() << "a silent controller went unnoticed";
  } catch (const ModbusError& e) {
    EXPECT_THAT(e.what(), HasSubstr("timed out"));
  }
  const double detected_s = seconds_since(t0);
  RecordProperty("half_open_detection_s", std::to_string(detected_s));
  EXPECT_LT(detected_s, kHalfOpenDetectMaxS);
}

}  // namespace
}  // namespace hilt::turntable
