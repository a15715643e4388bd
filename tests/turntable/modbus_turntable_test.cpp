// ModbusTurntable against the simulated table's Modbus server over real loopback TCP (and RTU over
// a pseudo-terminal pair): moves, attitude, rate mode, waits, watchdog, limits before any write,
// exceptions as clear errors, a controller that dies or stops answering, word orders.
#include "turntable/modbus_turntable.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <thread>

#include "served_table.hpp"
#include "tests/support/eventually.hpp"
#include "turntable/attitude.hpp"
#include "turntable/faults.hpp"
#include "turntable/in_position.hpp"
#include "turntable/limits.hpp"

namespace hilt::turntable {
using namespace hilt::turntable_sim;  // the simulated controllers these tests drive
namespace {

using hilt::testing::eventually;
using testing::generous_limits;
using ::testing::HasSubstr;
using testing::seconds_since;
using testing::ServedTable;
using namespace std::chrono_literals;

constexpr double kAngleTolDeg = 2e-3;        // f32 on the wire + the in-position window
constexpr double kAttitudeTol = 1e-4;        // |C - C_want| (rad-ish): f32 positions
constexpr double kWaitS = 5.0;               // wall seconds: moves take ~0.3 s at time scale 10
constexpr double kDeadControllerMaxS = 3.0;  // "within a few seconds" of a dead controller

ModbusOptions options_for(const ServedTable& table, StationLimits limits = generous_limits()) {
  ModbusOptions o = table.client_options();
  o.limits = limits;
  return o;
}

TEST(ModbusTurntable, ConnectAndIdentify) {
  ServedTable table;
  ModbusTurntable tt(options_for(table));
  tt.connect();
  const Identity id = tt.identify();
  EXPECT_EQ(id.axis_count, 3);
  EXPECT_EQ(id.firmware_version, 0x0100);
  EXPECT_THAT(id.description,
              HasSubstr("Modbus TCP 127.0.0.1:" + std::to_string(table.server().port())));
  EXPECT_THAT(id.description, HasSubstr("TT-MB-1"));
  const TurntableStatus s = tt.status();
  EXPECT_TRUE(s.ready);
  EXPECT_TRUE(s.all_in_position);
  EXPECT_FALSE(s.remote_enabled);
}

// A second host finds remote control enabled by the first: refused before it writes anything.
TEST(ModbusTurntable, EnableIsRefusedWhileAnotherHostHoldsRemoteControl) {
  ServedTable table;
  ModbusTurntable first(options_for(table));
  first.connect();
  first.enable();
  ModbusTurntable second(options_for(table));
  second.connect();
  try {
    second.enable();
    FAIL() << "a second host enabled a table another host drives";
  } catch (const FaultError& e) {
    EXPECT_THAT(e.what(), HasSubstr("enable refused: remote control is already enabled (status "
                                    "register 0 bit 5): another host is driving the table"));
  }
  EXPECT_EQ(second.heartbeats_written(), 0u);    // no heartbeat: nothing written
  EXPECT_TRUE(table.server().remote_enabled());  // the first host keeps the table
  first.disable();
}

TEST(ModbusTurntable, MoveWaitInPositionAndHeartbeat) {
  ServedTable table;
  SteadyClock clock;
  ModbusTurntable tt(options_for(table));
  tt.connect();
  EXPECT_THROW(tt.move_to(Axis::kOuter, 90, 50, 100), Error);  // not enabled yet
  tt.enable();
  EXPECT_TRUE(table.server().remote_enabled());
  tt.move_to(Axis::kOuter, 90, 50, 100);
  tt.move_to(Axis::kMiddle, -30, 50, 100);  // negative wraps to 330
  EXPECT_FALSE(tt.status().all_in_position);
  ASSERT_TRUE(wait_in_position(tt, clock, {90, 330, kAnyPosition}, kWaitS));
  const TurntableStatus s = tt.status();
  EXPECT_NEAR(s.axes[0].position_deg, 90, kAngleTolDeg);
  EXPECT_NEAR(s.axes[1].position_deg, 330, kAngleTolDeg);
  EXPECT_NEAR(table.axis(0).angle_deg, 90, kAngleTolDeg);
  EXPECT_NEAR(table.axis(1).angle_deg, 330, kAngleTolDeg);
  EXPECT_TRUE(s.axes[0].in_position);
  // Heartbeats keep the watchdog (1 s) quiet: 7 more beats, every 200 ms, span 6 periods
  // (1.2 s), longer than the watchdog, enabled without a fault.
  const auto beats0 = tt.heartbeats_written();
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(eventually([&] { return tt.heartbeats_written() - beats0 >= 7; }, 5s));
  EXPECT_GE(seconds_since(t0), 1.0);
  EXPECT_EQ(table.server().fault_code(), 0);
  EXPECT_TRUE(tt.status().remote_enabled);
  tt.disable();
  EXPECT_FALSE(table.server().remote_enabled());
}

TEST(ModbusTurntable, EnuAndAttitudesMatchTheModelGeometry) {
  const double zero_az = 30.0;
  ServedTable table({}, 10.0, zero_az);
  SteadyClock clock;
  ModbusTurntable tt(options_for(table));
  tt.connect();
  tt.enable();
  MoveProfile fast;
  fast.max_rate_dps = {100, 100, 100};
  fast.accel_dps2 = {200, 200, 200};
  ASSERT_TRUE(wait_in_position(tt, clock, set_enu(tt, zero_az, fast), kWaitS));
  EXPECT_NEAR((table.C_b_n() - Eigen::Matrix3d::Identity()).norm(), 0, kAttitudeTol);
  EXPECT_NEAR(tt.status().axes[0].position_deg, 330, kAngleTolDeg);
  for (const Attitude want :
       {Attitude{100, 20, -30}, Attitude{271.5, -45, 170}, Attitude{5, 80, 10}}) {
    ASSERT_TRUE(wait_in_position(tt, clock, set_attitude(tt, want, zero_az, fast), kWaitS));
    EXPECT_NEAR((table.C_b_n() - C_b_n_from_attitude(want)).norm(), 0, kAttitudeTol)
        << want.heading_deg;
  }
}

TEST(ModbusTurntable, RateModeAndStop) {
  ServedTable table;
  ModbusTurntable tt(options_for(table));
  tt.enable();
  tt.set_rate(Axis::kInner, -12, 100);
  // At speed after 0.12 s of model time (12 ms at time scale 10).
  TurntableStatus s;
  EXPECT_TRUE(eventually([&] {
    s = tt.status();
    return std::abs(s.axes[2].rate_dps + 12) < 1e-4;
  })) << s.axes[2].rate_dps;
  EXPECT_TRUE(s.axes[2].moving);
  EXPECT_TRUE(s.any_moving);
  EXPECT_FALSE(s.all_in_position);
  tt.stop_all();
  EXPECT_TRUE(eventually([&] {
    s = tt.status();
    return !s.any_moving;
  }));
  EXPECT_EQ(s.axes[2].rate_dps, 0);
  EXPECT_TRUE(tt.status().remote_enabled);  // stop holds, stays enabled
}

TEST(ModbusTurntable, WatchdogTripsWhenHeartbeatsStop) {
  ServedTable table;
  SteadyClock clock;
  ModbusTurntable tt(options_for(table));
  tt.enable();
  tt.move_to(Axis::kOuter, 180, 2, 100);  // 90 s of model time: still moving when it trips
  tt.suspend_heartbeat();
  try {
    wait_in_position(tt, clock, {180, kAnyPosition, kAnyPosition}, kWaitS);
    FAIL() << "no watchdog";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("fault 7 (watchdog expired)"));
  }
  const TurntableStatus s = tt.status();
  EXPECT_EQ(s.fault_code, 7);
  EXPECT_FALSE(s.remote_enabled);
  EXPECT_TRUE(eventually([&] { return tt.status().axes[0].rate_dps == 0; }));  // stopped
  EXPECT_LT(tt.status().axes[0].position_deg, 90);
  try {
    tt.enable();
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("enable refused: controller fault 7 (watchdog expired)"));
  }
  tt.clear_fault();
  tt.enable();
  EXPECT_TRUE(tt.status().remote_enabled);
}

TEST(ModbusTurntable, StationLimitsRefuseBeforeAnyRegisterIsWritten) {
  ServedTable table;
  StationLimits tight;
  tight.axes = {AxisLimits{10, 20}, AxisLimits{5, 10}, AxisLimits{12, 50}};
  ModbusTurntable tt(options_for(table, tight));
  tt.enable();
  tt.suspend_heartbeat();  // heartbeats are writes too: keep them out of the count
  const auto before = table.server().registers();
  const auto writes = table.server().write_requests();
  EXPECT_THROW(tt.move_to(Axis::kOuter, 10, 10.5, 10), LimitError);
  EXPECT_THROW(tt.move_to(Axis::kMiddle, 10, 5, 11), LimitError);
  EXPECT_THROW(tt.move_to(Axis::kOuter, 10, 0, 10), LimitError);
  EXPECT_THROW(tt.move_to(Axis::kOuter, NAN, 5, 10), LimitError);
  EXPECT_THROW(tt.set_rate(Axis::kInner, 12.01, 10), LimitError);
  EXPECT_THROW(tt.set_rate(Axis::kInner, -12.01, 10), LimitError);
  // One axis beyond its limit refuses the whole multi-axis move.
  EXPECT_THROW(tt.move_axes({0, 0, 0}, {10, 6, 12}, {20, 10, 50}), LimitError);
  try {
    tt.move_to(Axis::kOuter, 10, 20, 10);
  } catch (const LimitError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("move axis outer: rate 20 deg/s exceeds the station limit 10 deg/s"));
  }
  EXPECT_EQ(table.server().write_requests(), writes);
  const auto after = table.server().registers();
  for (int a = 0; a < TurntableServer::kRegisterCount; ++a) {
    const int off = (a - 100) % 20;
    if (a >= 100 && (off == 10 || off == 11 || off == 12 || off == 13 || off == 14))
      continue;  // actuals
    EXPECT_EQ(after[static_cast<std::size_t>(a)], before[static_cast<std::size_t>(a)])
        << "register " << a;
  }
  tt.disable();
}

TEST(ModbusTurntable, ModbusExceptionsBecomeClearErrors) {
  ServedTable table;
  StationLimits loose;  // looser than the table (outer 400 deg/s): the controller refuses
  loose.axes = {AxisLimits{1000, 1000}, AxisLimits{1000, 1000}, AxisLimits{1000, 1000}};
  {
    ModbusTurntable tt(options_for(table, loose));
    tt.enable();
    try {
      tt.move_to(Axis::kOuter, 10, 500, 100);
      FAIL();
    } catch (const ModbusError& e) {
      EXPECT_EQ(e.exception_code(), 3);
      EXPECT_EQ(e.address(), 106);
      EXPECT_STREQ(
          e.what(),
          "write maximum rate axis outer (register 106): illegal data value (Modbus exception 3)");
    }
  }
  {  // A map reporting positions in [-180, 180) sends -90 for 270: out of TT-MB-1's range.
    ModbusOptions o = options_for(table);
    o.map.position_range = PositionRange::kPlusMinus180;
    ModbusTurntable tt(o);
    tt.enable();
    try {
      tt.move_to(Axis::kOuter, 270, 10, 10);
      FAIL();
    } catch (const ModbusError& e) {
      EXPECT_STREQ(e.what(),
                   "write target position axis outer (register 102): illegal data value (Modbus "
                   "exception 3)");
    }
  }
  {  // A wrong address in the map.
    ModbusOptions o = options_for(table);
    o.map.heartbeat_address = 7;
    ModbusTurntable tt(o);
    try {
      tt.enable();
      FAIL();
    } catch (const ModbusError& e) {
      EXPECT_EQ(e.exception_code(), 2);
      EXPECT_THAT(e.what(), HasSubstr("write heartbeat (register 7): illegal data address"));
    }
  }
}

TEST(ModbusTurntable, EmergencyStopAndAxisFaults) {
  ServedTable table;
  SteadyClock clock;
  ModbusTurntable tt(options_for(table));
  table.server().set_emergency_stop(true);
  const auto writes = table.server().write_requests();
  try {
    tt.enable();
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("enable refused: emergency stop active"));
  }
  EXPECT_EQ(table.server().write_requests(), writes);  // nothing written
  table.server().set_emergency_stop(false);
  tt.clear_fault();
  tt.enable();
  tt.move_to(Axis::kMiddle, 90, 10, 10);
  table.server().inject_following_error(1);
  try {
    wait_in_position(tt, clock, {kAnyPosition, 90, kAnyPosition}, kWaitS);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("controller fault 1 (axis following error)"));
  }
  EXPECT_TRUE(tt.status().axes[1].fault);
  try {
    tt.move_to(Axis::kMiddle, 90, 10, 10);
    FAIL();
  } catch (const ModbusError& e) {
    EXPECT_EQ(e.exception_code(), 4);
    EXPECT_THAT(e.what(), HasSubstr("; controller fault 1 (axis following error)"));
  }
}

TEST(ModbusTurntable, ServerKilledMidMoveIsReportedWithinTheTimeout) {
  auto table = std::make_unique<ServedTable>();
  ModbusTurntable tt(options_for(*table));
  tt.enable();
  tt.move_to(Axis::kOuter, 180, 2, 10);
  ASSERT_TRUE(eventually([&] { return table->axis(0).moving; }));  // under way
  table->server().stop();
  const auto t0 = std::chrono::steady_clock::now();
  try {
    tt.status();
    FAIL();
  } catch (const ModbusError& e) {
    EXPECT_EQ(e.exception_code(), 0);
    EXPECT_THAT(e.what(), HasSubstr("read status"));
    EXPECT_THAT(e.what(), HasSubstr("(register 0)"));
    EXPECT_THAT(e.what(), HasSubstr("after 3 attempts"));
  }
  const double report_s = seconds_since(t0);
  EXPECT_LT(report_s, kDeadControllerMaxS);
  std::printf("[ figure ] killed server reported after %.3f s\n", report_s);
  const auto t1 = std::chrono::steady_clock::now();
  tt.disable();  // logs the failure, never throws or hangs
  EXPECT_LT(seconds_since(t1), 2 * kDeadControllerMaxS);
  EXPECT_FALSE(tt.enabled());
}

TEST(ModbusTurntable, SilentControllerTimesOutBoundedAndRecovers) {
  ServedTable table;
  ModbusTurntable tt(options_for(table));
  tt.connect();
  table.server().set_drop_responses(true);
  auto t0 = std::chrono::steady_clock::now();
  try {
    tt.status();
    FAIL();
  } catch (const ModbusError& e) {
    EXPECT_EQ(e.errnum(), ETIMEDOUT);
    EXPECT_THAT(e.what(), HasSubstr("read status, fault code (register 0): Connection timed out "
                                    "(after 3 attempts, response timeout 500 ms"));
  }
  const double dead_s = seconds_since(t0);
  EXPECT_GT(dead_s, 1.4);  // three attempts of 0.5 s
  EXPECT_LT(dead_s, kDeadControllerMaxS);
  std::printf("[ figure ] silent controller reported after %.3f s\n", dead_s);
  // Slow answers beyond the timeout arrive late; the reconnect keeps transaction ids in step.
  table.server().set_drop_responses(false);
  table.server().set_response_delay(0.7);
  EXPECT_THROW(tt.status(), ModbusError);
  table.server().set_response_delay(0.2);  // slow but within the timeout
  EXPECT_TRUE(tt.status().ready);
  table.server().set_response_delay(0);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(tt.identify().axis_count, 3);
}

TEST(ModbusTurntable, NothingListeningFailsFast) {
  ServedTable table;
  ModbusOptions o = options_for(table);
  table.server().stop();
  ModbusTurntable tt(o);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    tt.connect();
    FAIL();
  } catch (const ModbusError& e) {
    EXPECT_THAT(e.what(), HasSubstr("connect: read status (register 0): Connection refused"));
  }
  EXPECT_LT(seconds_since(t0), 1.0);
}

TEST(ModbusTurntable, CdabMapAgainstCdabServer) {
  TurntableServerOptions so;
  so.word_order = WordOrder::kCDAB;
  ServedTable table(so);
  SteadyClock clock;
  ModbusOptions o = options_for(table);
  o.map.word_order = WordOrder::kCDAB;
  ModbusTurntable tt(o);
  tt.enable();
  tt.move_to(Axis::kOuter, 24.2, 50, 100);
  ASSERT_TRUE(wait_in_position(tt, clock, {24.2, kAnyPosition, kAnyPosition}, kWaitS));
  EXPECT_NEAR(tt.status().axes[0].position_deg, 24.2, kAngleTolDeg);
  const auto regs = table.server().registers();
  EXPECT_EQ(regs[102], 0x999A);  // the target as written, CDAB
  EXPECT_EQ(regs[103], 0x41C1);
}

TEST(ModbusTurntable, WrongWordOrderIsDetectedAsImplausible) {
  TurntableServerOptions so;
  so.word_order = WordOrder::kCDAB;
  ServedTable table(so);
  table.move_model(0, 24.2);
  table.move_model(2, 90.0);
  ASSERT_TRUE(eventually([&] { return !table.axis(0).moving && !table.axis(2).moving; }));
  ModbusTurntable tt(options_for(table));  // ABCD map
  try {
    tt.status();
    FAIL() << "CDAB read as ABCD went unnoticed";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("implausible actual position axis outer (register 110)"));
    EXPECT_THAT(e.what(), HasSubstr("check the map's word order (ABCD)"));
  }
}

TEST(ModbusTurntable, RtuOverAPseudoTerminalPair) {
  int master = -1, slave = -1;
  char name[256] = {};
  ASSERT_EQ(openpty(&master, &slave, name, nullptr, nullptr), 0) << std::strerror(errno);
  sim::TurntableModel model;
  const auto start = std::chrono::steady_clock::now();
  auto model_time = [&] {
    return 10.0 * std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  TurntableServer server(model, model_time);
  server.start_rtu(master);
  ModbusOptions o;
  o.endpoint.transport = ModbusTransport::kRtu;
  o.endpoint.device = name;
  o.endpoint.baud = 19200;
  o.endpoint.parity = 'E';
  o.limits = generous_limits();
  o.foreign_master_watch_s = testing::kQuickWatchS;
  {
    SteadyClock clock;
    ModbusTurntable tt(o);
    tt.connect();
    EXPECT_EQ(tt.identify().axis_count, 3);
    EXPECT_THAT(tt.identify().description,
                HasSubstr("Modbus RTU " + std::string(name) + " 19200 8E1 unit 1"));
    tt.enable();
    tt.move_to(Axis::kInner, 45, 50, 100);
    ASSERT_TRUE(wait_in_position(tt, clock, {kAnyPosition, kAnyPosition, 45}, kWaitS));
    EXPECT_NEAR(tt.status().axes[2].position_deg, 45, kAngleTolDeg);
    tt.disable();
  }
  {  // Another unit id on the bus: no answer, a timeout naming the device.
    o.unit_id = 2;
    o.response_timeout_s = 0.1;
    o.retries = 1;
    ModbusTurntable tt(o);
    try {
      tt.connect();
      FAIL();
    } catch (const ModbusError& e) {
      EXPECT_THAT(e.what(), HasSubstr("timed out"));
      EXPECT_THAT(e.what(), HasSubstr("unit 2"));
    }
  }
  server.stop();
  close(slave);
  close(master);
}

}  // namespace
}  // namespace hilt::turntable
