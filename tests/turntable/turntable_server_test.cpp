// The simulated table's Modbus server, driven by a plain libmodbus client over real loopback TCP:
// the TT-MB-1 map on the wire, exceptions 1/2/3/4, commands, watchdog, injected faults.
#include "turntable/sim/turntable_server.hpp"

#include <gtest/gtest.h>
#include <modbus/modbus.h>

#include <cerrno>
#include <thread>

#include "modbus/handle.hpp"
#include "served_table.hpp"
#include "tests/support/eventually.hpp"
#include "turntable/word_codec.hpp"

namespace hilt::turntable {
using namespace hilt::turntable_sim;  // the simulated controllers these tests drive
namespace {

using hilt::testing::eventually;
using testing::ServedTable;
using namespace std::chrono_literals;
constexpr double kAngleTolDeg = 1e-3;

class RawClient {
 public:
  explicit RawClient(int port) : ctx_(modbus_new_tcp("127.0.0.1", port)) {
    modbus_set_response_timeout(ctx_.get(), 0, 500000);
    EXPECT_EQ(modbus_connect(ctx_.get()), 0) << modbus_strerror(errno);
  }
  // Returns 0 or the Modbus exception code (or -errno for link errors).
  int write(int address, std::uint16_t value) {
    return result(modbus_write_register(ctx_.get(), address, value));
  }
  int write_f32(int address, float value, WordOrder order = WordOrder::kABCD) {
    const auto w = encode_f32(value, order);
    return result(modbus_write_registers(ctx_.get(), address, 2, w.data()));
  }
  int read(int address, int count, std::uint16_t* out) {
    return result(modbus_read_registers(ctx_.get(), address, count, out));
  }
  std::uint16_t read1(int address) {
    std::uint16_t v = 0xFFFF;
    EXPECT_EQ(read(address, 1, &v), 0) << address;
    return v;
  }
  float read_f32(int address, WordOrder order = WordOrder::kABCD) {
    std::array<std::uint16_t, 2> w{};
    EXPECT_EQ(read(address, 2, w.data()), 0);
    return decode_f32(w, order);
  }
  int read_input(int address) {
    std::uint16_t v = 0;
    return result(modbus_read_input_registers(ctx_.get(), address, 1, &v));
  }

 private:
  static int result(int rc) {
    if (rc != -1) return 0;
    const int code = modbus::exception_code(errno);
    return code != 0 ? code : -errno;
  }
  modbus::Context ctx_;
};

TEST(TurntableServer, IdentityRegistersAndUnknownAddresses) {
  ServedTable table;
  RawClient c(table.server().port());
  std::uint16_t regs[6] = {};
  ASSERT_EQ(c.read(0, 6, regs), 0);
  EXPECT_EQ(regs[0] & 1, 1);     // ready
  EXPECT_EQ(regs[0] & 2, 2);     // all in position at rest
  EXPECT_EQ(regs[0] & 0x20, 0);  // not enabled
  EXPECT_EQ(regs[1], 0);         // no fault
  EXPECT_EQ(regs[4], 3);         // axes
  EXPECT_EQ(regs[5], 0x0100);    // firmware
  std::uint16_t buf[20];
  EXPECT_EQ(c.read(6, 1, buf), 2);     // unknown controller register
  EXPECT_EQ(c.read(101, 1, buf), 2);   // the gap between mode and target position
  EXPECT_EQ(c.read(115, 1, buf), 2);   // past the axis status
  EXPECT_EQ(c.read(100, 16, buf), 2);  // a block that runs through a gap
  EXPECT_EQ(c.read(102, 13, buf), 0);  // targets .. axis status are contiguous
  EXPECT_EQ(c.read(160, 1, buf), 2);
  EXPECT_EQ(c.write(0, 1), 2);    // status is read-only
  EXPECT_EQ(c.write(110, 0), 2);  // actual position is read-only
  EXPECT_EQ(c.read_input(0), 1);  // function 4: TT-MB-1 has holding registers only
}

TEST(TurntableServer, CommandsAndAPositionMoveByTheMap) {
  ServedTable table;
  RawClient c(table.server().port());
  EXPECT_EQ(c.write(3, 5), 4);  // execute while not enabled: device failure
  ASSERT_EQ(c.write(2, 1), 0);
  ASSERT_EQ(c.write(3, 1), 0);  // enable
  EXPECT_EQ(c.read1(3), 0);     // the command register reads 0
  EXPECT_EQ(c.read1(0) & 0x20, 0x20);
  EXPECT_EQ(c.write(3, 9), 3);  // unknown command
  ASSERT_EQ(c.write(120, 0), 0);
  ASSERT_EQ(c.write_f32(122, 45.0f), 0);
  ASSERT_EQ(c.write_f32(126, 100.0f), 0);
  ASSERT_EQ(c.write_f32(128, 200.0f), 0);
  ASSERT_EQ(c.write(3, 5), 0);
  EXPECT_EQ(c.read1(0) & 2, 0);  // no longer all in position
  std::uint16_t beat = 2;
  EXPECT_TRUE(eventually(
      [&] {
        c.write(2, beat++);  // a changing heartbeat keeps the watchdog quiet
        return (c.read1(134) & 1) == 1;
      },
      5s, 20ms))
      << "middle axis never in position";
  EXPECT_NEAR(c.read_f32(130), 45.0, kAngleTolDeg);
  EXPECT_NEAR(table.axis(1).angle_deg, 45.0, kAngleTolDeg);
  EXPECT_NEAR(table.axis(0).angle_deg, 0.0, kAngleTolDeg);  // untouched axes stay
  ASSERT_EQ(c.write(3, 2), 0);                              // disable
  EXPECT_EQ(c.read1(0) & 0x20, 0);
}

TEST(TurntableServer, OutOfRangeTargetsAnswerException3) {
  ServedTable table;
  RawClient c(table.server().port());
  EXPECT_EQ(c.write_f32(102, 360.0f), 3);  // position in [0, 360)
  EXPECT_EQ(c.write_f32(102, -1.0f), 3);
  EXPECT_EQ(c.write_f32(106, 401.0f), 3);   // outer max rate 400
  EXPECT_EQ(c.write_f32(126, 301.0f), 3);   // middle max rate 300
  EXPECT_EQ(c.write_f32(148, 1001.0f), 3);  // inner accel 1000
  EXPECT_EQ(c.write_f32(144, -501.0f), 3);  // inner rate 500
  EXPECT_EQ(c.write_f32(108, 0.0f), 3);     // zero acceleration
  EXPECT_EQ(c.write(100, 2), 3);            // mode 0 or 1
  EXPECT_EQ(c.write_f32(102, 359.5f), 0);
  EXPECT_EQ(c.write_f32(146, 500.0f), 0);  // inner max rate at its limit
  // Half-written floats are checked at execute: accel 0 there is refused.
  ASSERT_EQ(c.write(2, 1), 0);
  ASSERT_EQ(c.write(3, 1), 0);
  ASSERT_EQ(c.write_f32(106, 10.0f), 0);
  ASSERT_EQ(c.write(108, 0), 0);  // high word only: accel 0.0
  EXPECT_EQ(c.write(3, 5), 3);
}

TEST(TurntableServer, WatchdogStopsAxesAndLatchesFault7) {
  ServedTable table;
  RawClient c(table.server().port());
  ASSERT_EQ(c.write(2, 1), 0);
  ASSERT_EQ(c.write(3, 1), 0);
  ASSERT_EQ(c.write(140, 1), 0);
  ASSERT_EQ(c.write_f32(144, 30.0f), 0);
  ASSERT_EQ(c.write_f32(148, 1000.0f), 0);
  ASSERT_EQ(c.write(3, 5), 0);
  // Rewriting the same heartbeat value is not a change: the watchdog trips after its 1 s.
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(eventually(
      [&] {
        c.write(2, 1);
        return c.read1(1) == 7;
      },
      5s, 50ms));
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 900ms);  // not before its time
  const std::uint16_t status = c.read1(0);
  EXPECT_EQ(status & 0x08, 0x08);  // fault
  EXPECT_EQ(status & 0x20, 0);     // remote control dropped
  EXPECT_EQ(c.write(3, 1), 4);     // enable refused while the fault is latched
  EXPECT_TRUE(eventually([&] { return table.axis(2).rate_dps == 0.0; }));  // decelerated
  EXPECT_EQ(c.write(3, 4), 0);                                             // clear fault
  EXPECT_EQ(c.read1(1), 0);
  EXPECT_EQ(c.write(3, 1), 0);
}

TEST(TurntableServer, InjectedFaults) {
  ServedTable table;
  RawClient c(table.server().port());
  table.server().set_emergency_stop(true);
  EXPECT_EQ(c.read1(0) & 0x19, 0x18);  // not ready, fault, e-stop
  EXPECT_EQ(c.read1(1), 3);
  EXPECT_EQ(c.write(3, 4), 4);  // cannot clear while the e-stop is active
  table.server().set_emergency_stop(false);
  EXPECT_EQ(c.write(3, 4), 0);
  EXPECT_EQ(c.read1(0) & 1, 1);
  table.server().inject_following_error(1);
  EXPECT_EQ(c.read1(1), 1);
  EXPECT_EQ(c.read1(134) & 8, 8);  // middle axis fault bit
  EXPECT_EQ(c.write(3, 4), 0);
  table.server().inject_amplifier_fault();
  EXPECT_EQ(c.read1(1), 5);
}

TEST(TurntableServer, CdabWordOrderOnTheWire) {
  TurntableServerOptions options;
  options.word_order = WordOrder::kCDAB;
  ServedTable table(options);
  table.move_model(0, 24.2);
  ASSERT_TRUE(eventually([&] { return !table.axis(0).moving; }));
  RawClient c(table.server().port());
  std::array<std::uint16_t, 2> w{};
  ASSERT_EQ(c.read(110, 2, w.data()), 0);
  EXPECT_EQ(w[0], 0x999A);
  EXPECT_EQ(w[1], 0x41C1);
  EXPECT_EQ(c.write_f32(102, 24.2f, WordOrder::kCDAB), 0);
  // 123456.0 in CDAB is 2000 47F1 -> out of range for a position: exception 3.
  EXPECT_EQ(c.write_f32(102, 123456.0f, WordOrder::kCDAB), 3);
}

TEST(TurntableServer, DroppedAndSlowResponses) {
  ServedTable table;
  RawClient c(table.server().port());
  table.server().set_response_delay(0.1);
  EXPECT_EQ(c.read1(4), 3);  // within the client's 0.5 s
  table.server().set_response_delay(0);
  table.server().set_drop_responses(true);
  std::uint16_t v = 0;
  EXPECT_EQ(c.read(4, 1, &v), -ETIMEDOUT);
  EXPECT_GE(table.server().requests(), 2u);
}

}  // namespace
}  // namespace hilt::turntable

// ---- fault drills (ControllerDrills): the server misbehaves as real controllers do -------------

namespace hilt::turntable {
namespace {

TurntableServerOptions with_drills(const ControllerDrills& d) {
  TurntableServerOptions o;
  o.drills = d;
  return o;
}

// Enables remote control and moves the inner axis to `target_deg` at 100 deg/s.
void command_inner_move(RawClient& c, float target_deg) {
  ASSERT_EQ(c.write(2, 1), 0);  // heartbeat
  ASSERT_EQ(c.write(3, 1), 0);  // enable
  ASSERT_EQ(c.write(140, 0), 0);
  ASSERT_EQ(c.write_f32(142, target_deg), 0);
  ASSERT_EQ(c.write_f32(146, 100.0f), 0);
  ASSERT_EQ(c.write_f32(148, 200.0f), 0);
  ASSERT_EQ(c.write(3, 5), 0);  // execute
}

TEST(TurntableServerDrills, AScanCycleShowsACommandsEffectOnlyAtTheNextScan) {
  ControllerDrills d;
  d.scan_s = 0.3;  // long enough to see from a test
  ServedTable table(with_drills(d));
  RawClient c(table.server().port());
  ASSERT_TRUE(eventually([&] { return (c.read1(0) & 32) == 0; }));  // a scan has passed
  ASSERT_EQ(c.write(2, 1), 0);
  ASSERT_EQ(c.write(3, 1), 0);  // enable
  // Right after the command the status still says "remote off" (the scan before it) ...
  const auto t0 = std::chrono::steady_clock::now();
  int stale_reads = 0;
  while ((c.read1(0) & 32) == 0) ++stale_reads;
  const double shown_after_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // ... and "remote on" within one scan.
  EXPECT_GE(stale_reads, 1);
  EXPECT_LE(shown_after_s, d.scan_s + 0.1);
  EXPECT_TRUE(table.server().remote_enabled());  // the command itself took effect at once
}

TEST(TurntableServerDrills, AMoveRingsDownPastItsTargetBeforeInPosition) {
  ControllerDrills d;
  d.settle_s = 0.5;
  d.overshoot_deg = 0.05;
  ServedTable table(with_drills(d), /*time_scale=*/10);
  RawClient c(table.server().port());
  command_inner_move(c, 20.0f);
  // The model's profile ends (~0.02 s of wall time at 10x); the controller keeps the axis
  // "moving" and off target while it rings down.
  ASSERT_TRUE(eventually([&] { return table.axis(2).in_position; }));
  double worst_deg = 0;
  int in_position_reads_while_off = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 0.3) {
    ASSERT_EQ(c.write(2, 2), 0);  // keep the watchdog fed
    const double off = std::abs(c.read_f32(150) - 20.0);
    worst_deg = std::max(worst_deg, off);
    if ((c.read1(154) & 1) != 0 && off > 1e-3) ++in_position_reads_while_off;
  }
  EXPECT_GT(worst_deg, 0.01);
  EXPECT_LE(worst_deg, d.overshoot_deg + 1e-4);
  EXPECT_EQ(in_position_reads_while_off, 0);
  ASSERT_TRUE(eventually([&] { return (c.read1(154) & 1) != 0; }, 2s));  // settled
  EXPECT_NEAR(c.read_f32(150), 20.0, kAngleTolDeg);
}

TEST(TurntableServerDrills, EveryNthReplyIsLate) {
  ControllerDrills d;
  d.late_every = 3;
  d.late_s = 0.2;
  ServedTable table(with_drills(d));
  RawClient c(table.server().port());
  int late = 0;
  for (int i = 0; i < 9; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    c.read1(4);
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > 0.15) ++late;
  }
  EXPECT_EQ(late, 3);
}

TEST(TurntableServerDrills, AWriteCanBeExecutedWithItsReplyLost) {
  ControllerDrills d;
  d.lose_write_reply_every = 2;
  ServedTable table(with_drills(d));
  RawClient c(table.server().port());
  EXPECT_EQ(c.write(2, 7), 0);           // write 1: answered
  EXPECT_EQ(c.write(2, 8), -ETIMEDOUT);  // write 2: executed, no reply
  EXPECT_EQ(c.read1(2), 8);
  EXPECT_EQ(table.server().write_requests(), 2u);
}

TEST(TurntableServerDrills, BusyAnswersException6ThenWorksAndAFailingEnableAnswers4) {
  ControllerDrills d;
  d.busy_count = 2;
  ServedTable busy(with_drills(d));
  RawClient c(busy.server().port());
  ASSERT_EQ(c.write(2, 1), 0);
  EXPECT_EQ(c.write(3, 1), 6);
  EXPECT_EQ(c.write(140, 0), 6);  // a mode write
  EXPECT_EQ(c.write(3, 1), 0);
  EXPECT_TRUE(busy.server().remote_enabled());
  ControllerDrills f;
  f.enable_fails = true;
  ServedTable failing(with_drills(f));
  RawClient c2(failing.server().port());
  EXPECT_EQ(c2.write(3, 1), 4);
  EXPECT_FALSE(failing.server().remote_enabled());
}

TEST(TurntableServerDrills, ARebootResetsTheConnectionAndComesBackAtPowerUpValues) {
  ControllerDrills d;
  d.reboot_at_s = 2.0;  // model time: 0.2 s of wall time at 10x
  d.reboot_s = 0.3;
  ServedTable table(with_drills(d));
  RawClient c(table.server().port());
  command_inner_move(c, 90.0f);
  EXPECT_EQ(c.read1(140), 0);
  ASSERT_TRUE(eventually([&] { return table.server().reboots() == 1; }));
  std::uint16_t v = 0;
  EXPECT_LT(c.read(0, 1, &v), 0);  // the connection was reset
  EXPECT_FALSE(table.server().remote_enabled());
  EXPECT_FALSE(table.axis(2).moving && table.axis(2).rate_dps > 50);  // the axes were stopped
  RawClient again(table.server().port());  // back after reboot_s, at power-up values
  ASSERT_TRUE(eventually(
      [&] {
        std::uint16_t st = 0;
        return again.read(0, 1, &st) == 0 && (st & 1) != 0;
      },
      3s));
  EXPECT_EQ(again.read1(1), 0);       // no fault
  EXPECT_EQ(again.read1(2), 0);       // heartbeat at power-up
  EXPECT_EQ(again.read1(0) & 32, 0);  // remote control off
}

}  // namespace
}  // namespace hilt::turntable
