// AclTurntable against hilt's simulated ACL controller (AclServer) over real loopback TCP and a
// pseudo-terminal, in both reply framings: moves land inside the window and the profiler's bit
// alone is not taken for done, the factory limits refuse before anything is sent, an interlock
// fault carries the controller's text, the safe stop leaves every axis Off with its interlock
// open, a second host is refused before anything is enabled, late and lost replies recover.
#include "turntable/acl_turntable.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <mutex>

#include "core/angles.hpp"
#include "sim/raw_pty.hpp"
#include "sim/turntable_model.hpp"
#include "tests/support/eventually.hpp"
#include "turntable/acl_link.hpp"
#include "turntable/acl_reply.hpp"
#include "turntable/attitude.hpp"
#include "turntable/faults.hpp"
#include "turntable/in_position.hpp"
#include "turntable/limits.hpp"
#include "turntable/sim/acl_server.hpp"

namespace hilt::turntable {
using namespace hilt::turntable_sim;  // the simulated controllers these tests drive
namespace {

using hilt::testing::eventually;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

constexpr double kTimeScale = 5.0;  // model seconds per wall second
constexpr double kWaitS = 10.0;

enum class Link { kTcp, kPty };

struct Case {
  Link link;
  AclFraming framing;
  std::string name;
};

// The simulated controller on its own thread, its model time the wall clock times kTimeScale.
class AclTable {
 public:
  explicit AclTable(Link link, AclFraming framing, ControllerDrills drills = {}) {
    AclServerOptions o;
    o.framing = framing;
    o.drills = drills;
    o.drills.scan_s = 0.010;
    if (drills.settle_s == 0) {
      o.drills.settle_s = 0.2;
      o.drills.overshoot_deg = 0.01;
    }
    server_ = std::make_unique<AclServer>(
        [this](const ModelFunction& f) {
          std::lock_guard lock(mutex_);
          f(model_, now());
        },
        o);
    options_.framing = framing;
    options_.keeper = false;  // the keeper's own tests run hilt as a process
    options_.response_timeout_s = 0.5;
    options_.limits.axes = {AxisLimits{100, 200}, AxisLimits{100, 200}, AxisLimits{1000, 2000}};
    if (link == Link::kTcp) {
      server_->start_tcp();
      options_.host = "127.0.0.1";
      options_.port = server_->port();
    } else {
      pty_ = sim::open_raw_pty("acl test");
      server_->start_serial(pty_.master);
      options_.transport = AclTransport::kSerial;
      options_.device = pty_.name;
    }
  }
  ~AclTable() {
    server_->stop();
    if (pty_.master >= 0) ::close(pty_.master);
    if (pty_.slave >= 0) ::close(pty_.slave);
  }
  double now() const {
    return kTimeScale *
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  AclOptions options() const { return options_; }
  AclServer& server() { return *server_; }
  double position(int k) {
    std::lock_guard lock(mutex_);
    return model_.axis(k, now()).angle_deg;
  }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::mutex mutex_;
  sim::TurntableModel model_;
  sim::RawPty pty_;
  AclOptions options_;
  std::unique_ptr<AclServer> server_;
};

class AclTurntableLinks : public ::testing::TestWithParam<Case> {};

TEST_P(AclTurntableLinks, MoveInner37_5AndEnuLandInTheWindowAfterTheProfilerBit) {
  AclTable table(GetParam().link, GetParam().framing);
  AclTurntable tt(table.options());
  tt.connect();
  EXPECT_THAT(tt.identify().description, HasSubstr("*IDN? hilt sim,ACUTROL3000"));
  tt.enable();
  tt.move_to(Axis::kInner, 37.5, 200, 400);
  // The profiler's bit comes while the read-back still rings: that read is not "done".
  SteadyClock clock;
  bool bit_before_settled = false;
  InPositionWait wait;
  wait.poll_s = 0.005;
  wait.on_status = [&](const TurntableStatus& s) {
    const AxisStatus& inner = s.axes[static_cast<std::size_t>(Axis::kInner)];
    if (inner.in_position && std::abs(wrap_180(inner.position_deg - 37.5)) > 0.002)
      bit_before_settled = true;
  };
  ASSERT_TRUE(wait_in_position(tt, clock, {kAnyPosition, kAnyPosition, 37.5}, kWaitS, wait));
  EXPECT_TRUE(bit_before_settled);
  const TurntableStatus s = tt.status();
  EXPECT_NEAR(wrap_180(s.axes[2].position_deg - 37.5), 0, 0.002);
  EXPECT_NEAR(wrap_180(table.position(2) - 37.5), 0, 1e-6);
  // ENU: every axis commanded in one message.
  const AxisAngles enu = set_enu(tt, 0.0, MoveProfile{{100, 100, 100}, {200, 200, 200}});
  ASSERT_TRUE(wait_in_position(tt, clock, {enu[0], enu[1], enu[2]}, kWaitS));
  for (int k = 0; k < kAxisCount; ++k)
    EXPECT_NEAR(wrap_180(table.position(k) - enu[static_cast<std::size_t>(k)]), 0, 0.002) << k;
  tt.disable();
  for (const AclServer::AxisView& a : table.server().axes()) {
    EXPECT_EQ(a.mode, 'O');
    EXPECT_FALSE(a.servoed);
  }
  EXPECT_FALSE(table.server().lockout());
}

INSTANTIATE_TEST_SUITE_P(Framings, AclTurntableLinks,
                         ::testing::Values(Case{Link::kTcp, AclFraming::kPrefixed, "TcpPrefixed"},
                                           Case{Link::kTcp, AclFraming::kLine, "TcpLine"},
                                           Case{Link::kPty, AclFraming::kPrefixed, "PtyPrefixed"},
                                           Case{Link::kPty, AclFraming::kLine, "PtyLine"}),
                         [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

TEST(AclTurntable, FactoryLimitRefusesBeforeAnythingIsSent) {
  AclTable table(Link::kTcp, AclFraming::kPrefixed);
  AclTurntable tt(table.options());
  tt.connect();
  ASSERT_TRUE(tt.controller_limits());
  EXPECT_DOUBLE_EQ(tt.controller_limits()->axes[2].max_rate_dps, 500);  // TT-MB-1 inner
  tt.enable();
  const std::uint64_t before = table.server().requests();
  try {
    tt.set_rate(Axis::kInner, 600, 100);
    FAIL() << "no refusal";
  } catch (const LimitError& e) {
    EXPECT_THAT(e.what(), HasSubstr("rate axis inner: rate 600 deg/s exceeds the controller's "
                                    "factory limit 500 deg/s"));
  }
  EXPECT_EQ(table.server().requests(), before);
  EXPECT_EQ(table.server().axes()[2].mode, 'O');
}

TEST(AclTurntable, InterlockFaultCarriesTheControllersTextAndTheSafeStopOpensEveryAxis) {
  AclTable table(Link::kTcp, AclFraming::kPrefixed);
  AclTurntable tt(table.options());
  tt.connect();
  tt.enable();
  tt.set_rate(Axis::kInner, 30, 100);
  ASSERT_TRUE(eventually([&] { return std::abs(tt.status().axes[2].rate_dps) > 10; }, 5s));
  table.server().trip(3, "Axis 3: hardware interlock INTLK1 open (test)");
  TurntableStatus s;
  ASSERT_TRUE(eventually([&] { return (s = tt.status()).fault; }, 5s));
  EXPECT_THAT(fault_description(s), HasSubstr("axis inner (3) interlock Fault"));
  EXPECT_THAT(fault_description(s), HasSubstr("Axis 3: hardware interlock INTLK1 open (test)"));
  EXPECT_THROW(check_no_fault(s, "run"), FaultError);
  tt.stop_all();
  tt.disable();
  for (const AclServer::AxisView& a : table.server().axes()) {
    EXPECT_EQ(a.mode, 'O');
    EXPECT_FALSE(a.servoed);
  }
  EXPECT_FALSE(table.server().lockout());
}

TEST(AclTurntable, AnotherHostDrivingTheTableIsRefusedAndLeftUntouched) {
  AclTable table(Link::kTcp, AclFraming::kPrefixed);
  table.server().take_as_foreign_host('P');
  AclTurntable tt(table.options());
  tt.connect();
  try {
    tt.enable();
    FAIL() << "enabled a table another host drives";
  } catch (const FaultError& e) {
    EXPECT_THAT(e.what(), HasSubstr("another host appears to drive the table"));
    EXPECT_THAT(e.what(), HasSubstr("lockout is already ON"));
    EXPECT_THAT(e.what(), HasSubstr("outer (1)"));
  }
  tt.stop_all();
  tt.disable();
  EXPECT_TRUE(table.server().lockout());
  for (const AclServer::AxisView& a : table.server().axes()) {
    EXPECT_EQ(a.mode, 'P');
    EXPECT_TRUE(a.servoed);
  }
}

TEST(AclTurntable, AModeHiltDidNotWriteIsAFault) {
  AclTable table(Link::kTcp, AclFraming::kPrefixed);
  AclTurntable tt(table.options());
  tt.connect();
  tt.enable();
  tt.move_to(Axis::kOuter, 10, 50, 100);
  EXPECT_FALSE(tt.status().fault);
  AclOptions other = table.options();
  AclLink intruder(other);
  intruder.command(":Mode:Rate 1");
  const TurntableStatus s = tt.status();
  ASSERT_TRUE(s.fault);
  EXPECT_THAT(s.fault_name, HasSubstr("axis outer (1) reads mode Rate, hilt set Position: another "
                                      "host is driving the table"));
}

TEST(AclTurntable, LateAndLostRepliesAreAskedAgainOnAReopenedLink) {
  ControllerDrills d;
  d.late_every = 4;
  // Beyond the client's timeout, 0.2 s here (0.5 and 0.7 before, in proportion: each late or lost
  // reply costs a timeout and a reopened link, so the case took 6 s).
  d.late_s = 0.3;
  d.lose_write_reply_every = 3;
  AclTable table(Link::kTcp, AclFraming::kPrefixed, d);
  AclOptions o = table.options();
  o.response_timeout_s = 0.2;
  AclTurntable tt(o);
  tt.connect();
  tt.enable();
  tt.move_to(Axis::kInner, 90, 200, 400);
  SteadyClock clock;
  ASSERT_TRUE(wait_in_position(tt, clock, {kAnyPosition, kAnyPosition, 90}, 20));
  EXPECT_NEAR(wrap_180(table.position(2) - 90), 0, 1e-6);
  tt.disable();
  EXPECT_EQ(table.server().axes()[2].mode, 'O');
}

TEST(AclTurntable, ControllerRestartIsRemoteControlLost) {
  AclTable table(Link::kTcp, AclFraming::kPrefixed);
  AclTurntable tt(table.options());
  tt.connect();
  tt.enable();
  AclLink other(table.options());
  other.command(":Utility:Lockout OFF");  // what a restart leaves (and the front panel taking over)
  const TurntableStatus s = tt.status();
  EXPECT_TRUE(s.remote_lost);
  EXPECT_THAT(fault_description(s), HasSubstr("remote control lost"));
}

TEST(AclReply, ReadsLettersWordsDecimalsAndRangesTolerantly) {
  EXPECT_EQ(parse_acl_mode("P", "m"), AclMode::kPosition);
  EXPECT_EQ(parse_acl_mode("Position", "m"), AclMode::kPosition);
  EXPECT_EQ(parse_acl_mode("rate", "m"), AclMode::kRate);
  EXPECT_EQ(parse_acl_mode("O", "m"), AclMode::kOff);
  EXPECT_EQ(parse_acl_mode("Synthesis", "m"), AclMode::kOther);
  EXPECT_THROW(parse_acl_mode("Q", "m"), Error);
  EXPECT_DOUBLE_EQ(parse_acl_number("10.0001", "n"), 10.0001);
  EXPECT_DOUBLE_EQ(parse_acl_number(" -32.19877 ", "n"), -32.19877);
  EXPECT_DOUBLE_EQ(parse_acl_number("1.5 E 2", "n"), 150);
  EXPECT_THROW(parse_acl_number("12deg", "n"), Error);
  EXPECT_EQ(split_results("10.0001;44.1250;0.0001").size(), 3u);
  EXPECT_EQ(split_results("P;R;P;").size(), 3u);
  EXPECT_EQ(parse_acl_interlock("Fault", "i"), AclInterlock::kFault);
  EXPECT_EQ(parse_acl_interlock("Closed", "i"), AclInterlock::kClosed);
  EXPECT_EQ(parse_acl_interlock("open", "i"), AclInterlock::kOpen);
}

TEST(AclLinkTest, AReplyOutOfStepWithTheStationsFramingIsAnErrorNotAReply) {
  AclTable line_table(Link::kTcp, AclFraming::kLine);
  AclOptions o = line_table.options();
  o.framing = AclFraming::kPrefixed;  // the station says prefixed, the controller answers lines
  o.retries = 0;
  AclLink link(o);
  try {
    link.request("*IDN?");
    FAIL() << "a line taken for a prefixed reply";
  } catch (const AclError&) {
    FAIL() << "a line taken for an error reply";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("check the station's framing and byte_order"));
  }
  EXPECT_FALSE(link.is_open());
}

}  // namespace
}  // namespace hilt::turntable
