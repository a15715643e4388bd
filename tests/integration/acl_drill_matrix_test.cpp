// The drill matrix's ACL rows (docs/turntable.md "Fault drills"): each drill of the simulated
// ACL controller in both reply framings x a run of ci-drill (ci-acceptance's scheme and estimate;
// the whole ci-acceptance on the pty once) from `hilt run` against `hilt sim --tt-protocol acl`.
// Every cell ends PASS, or ABORTED with the cause in words in the
// database and the table left safe (every axis Off, unservoed and at rest, the lockout off, read
// from the controller), with no hang (each cell bounded in time).
#include <algorithm>

#include "db/results_store.hpp"
#include "tests/integration/hilt_acl_sim_fixture.hpp"
#include "tests/support/text.hpp"

namespace hilt {
namespace {

constexpr auto kCellBound = 150s;

struct AclDrill {
  std::string name;
  AclLine line;
  std::vector<std::string> sim_args;
  bool passes;
  std::string cause;  // what an abort's reason must say
  int timeout_ms = 500;
  bool retries = false;  // hilt must have asked again on a reopened link (its log says so)
  bool full = false;     // the whole ci-acceptance, else ci-drill (its scheme and estimate)
};

const std::string kAskedAgain = "reopening and asking again";

void PrintTo(const AclDrill& d, std::ostream* os) { *os << d.name; }

std::string at(double rig_s) { return std::to_string(rig_s); }

const std::vector<AclDrill>& drills() {
  static const std::vector<AclDrill> d = {
      {"PrefixedSlowScanAndLongRingDown",
       AclLine::kTcpPrefixed,
       {"--tt-scan-ms", "50", "--tt-settle-s", "0.5", "--tt-overshoot", "0.05"},
       true,
       ""},
      {"PrefixedOneReplyInTwentyLate",
       AclLine::kTcpPrefixed,
       {"--modbus-late-every", "20", "--modbus-late-s", "0.7"},
       true,
       "",
       500,
       true},
      {"LineOneReplyInTwentyLate",
       AclLine::kTcpLine,
       {"--modbus-late-every", "20", "--modbus-late-s", "0.7"},
       true,
       "",
       500,
       true},
      {"PrefixedDroppedCommandReplies",
       AclLine::kTcpPrefixed,
       {"--modbus-lose-write-reply-every", "3"},
       true,
       "",
       200,
       true},
      // The one whole ci-acceptance over a serial ACL line.
      {"LinePtyDroppedCommandReplies",
       AclLine::kPtyLine,
       {"--modbus-lose-write-reply-every", "3"},
       true,
       "",
       200,
       true,
       true},
      {"PrefixedInterlockFaultMidScheme",
       AclLine::kTcpPrefixed,
       {"--tt-fault-at", at(kAclMidScheme)},
       false,
       "Axis 3: hardware interlock INTLK1 open",
       500,
       false,
       false},
      {"LinePtyInterlockFaultMidScheme",
       AclLine::kPtyLine,
       {"--tt-fault-at", at(kAclMidScheme)},
       false,
       "Axis 3: hardware interlock INTLK1 open",
       500,
       false,
       false},
      {"PrefixedRestartMidScheme",
       AclLine::kTcpPrefixed,
       {"--tt-reboot-at", at(kAclMidScheme), "--tt-reboot-s", "1"},
       false,
       "remote control lost"},
      {"LineRestartMidScheme",
       AclLine::kTcpLine,
       {"--tt-reboot-at", at(kAclMidScheme), "--tt-reboot-s", "1"},
       false,
       "remote control lost"},
  };
  return d;
}

class AclDrillMatrixTest : public HiltAclSimTest, public ::testing::WithParamInterface<AclDrill> {};

TEST_P(AclDrillMatrixTest, EndsPassOrAbortedSafely) {
  const AclDrill& drill = GetParam();
  timeout_ms_ = drill.timeout_ms;
  // The late replies are counted at kReplyDrillTimeScale (one reply in 20 late gave one re-ask
  // there); a lost reply in three bites often enough at any scale.
  const bool late =
      std::ranges::find(drill.sim_args, "--modbus-late-every") != drill.sim_args.end();
  start(drill.line, drill.sim_args, late ? kReplyDrillTimeScale : kTimeScale);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::string> args = run_args();
  if (!drill.full) args[2] = kCiDrill;
  ChildProcess run(args);
  const std::optional<int> code = run.wait(kCellBound);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  RecordProperty("wall_s", std::to_string(wall_s));
  ASSERT_TRUE(code) << drill.name << ": hilt run hung (no end within the bound)";
  db::ResultsStore store = db::ResultsStore::open(db_);
  const std::vector<db::RunSummary> runs = store.history();
  ASSERT_EQ(runs.size(), 1u) << run.out() << run.err();
  const db::RunRecord record = store.run(runs[0].id);
  std::cerr << "[acl drill " << drill.name << "] exit " << *code << " after " << wall_s
            << " s: " << to_string(record.summary.status) << " " << record.summary.reason << '\n';
  if (drill.passes) {
    EXPECT_EQ(*code, 0) << run.out() << run.err();
    EXPECT_EQ(record.summary.status, RunStatus::kPassed) << record.summary.reason;
    if (drill.retries) {
      const std::size_t asked_again = testing::occurrences(run.err(), kAskedAgain);
      std::cerr << "[acl drill " << drill.name << "] asked again " << asked_again << " times\n";
      EXPECT_GE(asked_again, 1u) << run.err();
    }
  } else {
    EXPECT_EQ(*code, 2) << run.out() << run.err();
    EXPECT_EQ(record.summary.status, RunStatus::kAborted);
    EXPECT_THAT(record.summary.reason, HasSubstr(drill.cause)) << record.summary.reason;
    if (drill.name.ends_with("MidScheme")) {  // the drill landed where it was scheduled
      EXPECT_THAT(record.summary.reason, HasSubstr("step 3 (scheme")) << record.summary.reason;
    }
  }
  expect_table_safe();
}

INSTANTIATE_TEST_SUITE_P(AclDrills, AclDrillMatrixTest, ::testing::ValuesIn(drills()),
                         [](const ::testing::TestParamInfo<AclDrill>& i) { return i.param.name; });

}  // namespace
}  // namespace hilt
