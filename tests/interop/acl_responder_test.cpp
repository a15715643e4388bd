// hilt's ACL driver against an ACL controller it did not write: acl_responder.py, a TCP server on
// 127.0.0.1 written from the ICD's part B (the language) alone, run with the system Python. Each
// reading part B leaves open is one responder option (reply framing, mode letters or words, 4 or
// 5 decimals, positions in [0, 360) or (-180, 180]); the driver must drive it in every one: a move
// of the inner axis to 37.5 deg and ENU inside the window, the safe stop (every axis Off,
// interlocks open, lockout off, read back from the responder), the factory rate limit refusing a
// rate before anything is sent, an interlock trip turned into a fault with the responder's own
// text, and a responder another host already drives refused and left as it was.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "core/angles.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/eventually.hpp"
#include "tests/support/temp_dir.hpp"
#include "turntable/acl_link.hpp"
#include "turntable/acl_reply.hpp"
#include "turntable/acl_turntable.hpp"
#include "turntable/attitude.hpp"
#include "turntable/faults.hpp"
#include "turntable/in_position.hpp"
#include "turntable/limits.hpp"

namespace hilt::turntable {
namespace {

using hilt::testing::ChildProcess;
using hilt::testing::eventually;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

const std::string kResponder = HILT_SOURCE_DIR "/tests/interop/acl_responder.py";
constexpr double kWaitS = 15;

struct Reading {
  std::string name;
  std::vector<std::string> args;  // the responder's options
  AclFraming framing;
  AclTerminator terminator;
};

void PrintTo(const Reading& r, std::ostream* os) { *os << r.name; }

class Responder {
 public:
  explicit Responder(std::vector<std::string> args) {
    std::vector<std::string> argv{"/usr/bin/python3",
                                  kResponder,
                                  "--time-scale",
                                  "4",
                                  "--log",
                                  (tmp_.path() / "log.jsonl").string()};
    argv.insert(argv.end(), args.begin(), args.end());
    child_ = std::make_unique<ChildProcess>(argv);
    const std::optional<std::string> line = child_->read_line(10s);
    if (!line || !line->starts_with("PORT "))
      throw Error("the ACL responder did not start: " + child_->err());
    port_ = std::stoi(line->substr(5));
  }
  ~Responder() {
    child_->signal(SIGTERM);
    child_->wait(5s);
  }
  AclOptions options(AclFraming framing, AclTerminator terminator = AclTerminator::kCrLf) const {
    AclOptions o;
    o.port = port_;
    o.framing = framing;
    o.terminator = terminator;
    o.keeper = false;
    o.limits.axes = {AxisLimits{100, 200}, AxisLimits{100, 200}, AxisLimits{100, 200}};
    return o;
  }
  // Asks the responder itself (a second connection, as a front panel would look).
  std::string ask(const std::string& message, AclFraming framing) const {
    AclLink link(options(framing));
    return link.request(message);
  }

 private:
  hilt::testing::TempDir tmp_{"hilt-acl-responder"};
  std::unique_ptr<ChildProcess> child_;
  int port_ = 0;
};

class AclAgainstResponder : public ::testing::TestWithParam<Reading> {};

TEST_P(AclAgainstResponder, MovesInner37_5AndEnuInsideTheWindowThenLeavesEveryAxisOffAndOpen) {
  const Reading& r = GetParam();
  Responder responder(r.args);
  AclTurntable tt(responder.options(r.framing, r.terminator));
  tt.connect();
  EXPECT_THAT(tt.identify().description, HasSubstr("Acutronic R&D USA,Acutrol3000,4711"));
  tt.enable();
  tt.move_to(Axis::kInner, 37.5, 60, 100);
  SteadyClock clock;
  ASSERT_TRUE(wait_in_position(tt, clock, {kAnyPosition, kAnyPosition, 37.5}, kWaitS));
  EXPECT_NEAR(wrap_180(tt.status().axes[2].position_deg - 37.5), 0, 0.002);
  const AxisAngles enu = set_enu(tt, 0.0, MoveProfile{{60, 60, 60}, {100, 100, 100}});
  ASSERT_TRUE(wait_in_position(tt, clock, {enu[0], enu[1], enu[2]}, kWaitS));
  const std::vector<std::string> read =
      split_results(responder.ask(":Read:Position? 1;Position? 2;Position? 3", r.framing));
  ASSERT_EQ(read.size(), 3u);
  for (int k = 0; k < kAxisCount; ++k)
    EXPECT_NEAR(wrap_180(parse_acl_number(read[static_cast<std::size_t>(k)], "read") -
                         enu[static_cast<std::size_t>(k)]),
                0, 0.002);
  tt.disable();
  const std::vector<std::string> after = split_results(responder.ask(
      ":Mode? 1;:Mode? 2;:Mode? 3;:Interlock? 1;:Interlock? 2;:Interlock? 3;:U:L?", r.framing));
  ASSERT_EQ(after.size(), 7u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(parse_acl_mode(after[static_cast<std::size_t>(i)], "mode"), AclMode::kOff);
    EXPECT_EQ(parse_acl_interlock(after[static_cast<std::size_t>(3 + i)], "il"),
              AclInterlock::kOpen);
  }
  EXPECT_EQ(after[6], "OFF");
}

INSTANTIATE_TEST_SUITE_P(PartBReadings, AclAgainstResponder,
                         ::testing::Values(Reading{"PrefixedLetters4DecimalsPm180",
                                                   {"--framing", "prefixed", "--mode-reply",
                                                    "letter", "--decimals", "4", "--range", "180"},
                                                   AclFraming::kPrefixed,
                                                   AclTerminator::kCrLf},
                                           Reading{"PrefixedWords5Decimals0To360",
                                                   {"--framing", "prefixed", "--mode-reply", "word",
                                                    "--decimals", "5", "--range", "360"},
                                                   AclFraming::kPrefixed,
                                                   AclTerminator::kLf},
                                           Reading{"LineLfWords5Decimals0To360",
                                                   {"--framing", "line", "--line-end", "lf",
                                                    "--mode-reply", "word", "--decimals", "5",
                                                    "--range", "360"},
                                                   AclFraming::kLine,
                                                   AclTerminator::kCrLf},
                                           Reading{"LineCrLfLetters4DecimalsPm180StrictReset",
                                                   {"--framing", "line", "--line-end", "crlf",
                                                    "--decimals", "4", "--strict-reset"},
                                                   AclFraming::kLine,
                                                   AclTerminator::kLf}),
                         [](const ::testing::TestParamInfo<Reading>& i) { return i.param.name; });

TEST(AclAgainstResponderLimits, AFactoryRateLimitBelowTheRateRefusesBeforeAnythingIsSent) {
  Responder responder({"--abs-rate", "3:20"});
  AclTurntable tt(responder.options(AclFraming::kPrefixed));
  tt.connect();
  ASSERT_TRUE(tt.controller_limits());
  EXPECT_DOUBLE_EQ(tt.controller_limits()->axes[2].max_rate_dps, 20);
  tt.enable();
  try {
    tt.set_rate(Axis::kInner, 30, 50);
    FAIL() << "no refusal";
  } catch (const LimitError& e) {
    EXPECT_THAT(e.what(), HasSubstr("rate axis inner: rate 30 deg/s exceeds the controller's "
                                    "factory limit 20 deg/s (:Limit:Absolute? 3"));
  }
  EXPECT_EQ(parse_acl_mode(responder.ask(":Mode? 3", AclFraming::kPrefixed), "mode"),
            AclMode::kOff);
}

TEST(AclAgainstResponderFaults, AnInterlockTripIsAFaultWithTheControllersText) {
  Responder responder({"--trip", "3:1.0"});
  AclTurntable tt(responder.options(AclFraming::kPrefixed));
  tt.connect();
  tt.enable();
  tt.set_rate(Axis::kInner, 20, 50);
  TurntableStatus s;
  ASSERT_TRUE(eventually([&] { return (s = tt.status()).fault; }, 10s));
  EXPECT_THAT(fault_description(s),
              HasSubstr("Axis 3 hardware interlock INTLK1 open: drive amplifier fault"));
  EXPECT_TRUE(s.axes[2].fault);
  tt.disable();
  EXPECT_EQ(responder.ask(":Interlock? 1;:Interlock? 2;:U:L?", AclFraming::kPrefixed),
            "Open;Open;OFF");
}

TEST(AclAgainstResponderForeign, ATableAnotherHostDrivesIsRefusedAndLeftAsItWas) {
  Responder responder({"--foreign"});
  AclTurntable tt(responder.options(AclFraming::kPrefixed));
  tt.connect();
  EXPECT_THROW(tt.enable(), FaultError);
  tt.stop_all();
  tt.disable();
  EXPECT_EQ(responder.ask(":U:L?;:Interlock? 1;:Mode? 1", AclFraming::kPrefixed), "ON;Close;P");
}

}  // namespace
}  // namespace hilt::turntable
