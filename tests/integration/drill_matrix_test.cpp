// The fault-drill matrix (docs/turntable.md "Fault drills"): each drill of the simulated
// controller and of the unit's stream x a run from `hilt run` against `hilt sim` over real
// loopback links (Modbus TCP for the table; for the unit a pty, the stable symlink to it, or
// loopback TCP): ci-drill (ci-acceptance's scheme and estimate, ci-drill.yaml), and the whole
// ci-acceptance over RTU once. The drills that the client rides out must show in hilt run's log
// (retried attempts, busy answers asked again). Every cell ends PASS with the estimates where
// they belong, or ABORTED with the cause in words in the database, the table stopped and not
// commanded again (checked on the server), the capture on disk as recorded, and no hang (each cell
// bounded in time).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "core/sha256.hpp"
#include "tests/integration/hilt_sim_fixture.hpp"
#include "tests/support/text.hpp"

namespace hilt {
namespace {

// The truth of hilt sim (fixture) and what the estimators resolve in one cycle at 6 and 12 deg/s.
constexpr double kTrueDtGe = 3.5e-4, kTrueDtGa = 5.2e-4;
constexpr double kDtGeTolS = 5e-6, kDtGaTolS = 40e-6;
constexpr auto kCellBound = 150s;  // wall time of one run, PASS or not

struct Drill {
  Drill(std::string n, std::vector<std::string> args, bool pass, std::string why,
        UnitLine unit_line = UnitLine::kPty, std::string sidecar_event = {}, bool crc = false,
        bool over_rtu = false, std::string log_line = {}, std::size_t log_times = 0,
        bool full_run = false)
      : name(std::move(n)),
        sim_args(std::move(args)),
        passes(pass),
        cause(std::move(why)),
        line(unit_line),
        event(std::move(sidecar_event)),
        crc_errors(crc),
        rtu(over_rtu),
        bite(std::move(log_line)),
        bites(log_times),
        full(full_run) {}
  std::string name;
  std::vector<std::string> sim_args;
  bool passes;        // else ABORTED with `cause` in the run's reason
  std::string cause;  // what the reason must say
  UnitLine line;
  std::string event;  // a link_events kind some capture's sidecar must record
  bool crc_errors;    // the sidecars must count CRC errors and skipped bytes
  bool rtu;           // the table over Modbus RTU on a pty
  std::string bite;   // a line of hilt run's debug log that shows the drill bit, at least
  std::size_t bites;  // this many times
  bool full;          // the whole ci-acceptance, else ci-drill (its scheme and estimate)
};

// Failed Modbus attempts (each retried), heartbeat writes whose reply was lost (the heartbeat has
// one attempt: most writes are heartbeats) and busy answers asked again, as hilt run logs them.
const std::string kRetried = "attempt 1/3 failed";
const std::string kHeartbeatLost = "write heartbeat (register 2) failed";
const std::string kBusy = "busy, asking again";
// How the reason of a run aborted in the first scheme of ci-drill (and ci-acceptance) begins.
const std::string kInTheScheme = "step 3 (scheme";

void PrintTo(const Drill& d, std::ostream* os) { *os << d.name; }

std::string at(double rig_s) { return std::to_string(rig_s); }

// The drills on the controller's replies act in wall time, and a run at kReplyDrillTimeScale lasts
// a few seconds of it (ci-drill about 4 s, the late replies' own waits on top): fewer replies to
// act on than at 50. Every 10th write's reply is lost (was every 25th: 1 bite measured at 200, 0
// likely on a faster machine); a cell with one reply in 20 late must see at least 3 retried
// attempts (was 5: 5 and 6 measured at 200, 7 at 50, most of them in the attitude step, whose wall
// time the rig's scale does not change).
constexpr std::size_t kLateBites = 3;
const std::string kLoseWriteEvery = "10";

const std::vector<Drill>& drills() {
  static const std::vector<Drill> d = {
      {"SlowScanAndLongRingDown",
       {"--tt-scan-ms", "50", "--tt-settle-s", "0.5", "--tt-overshoot", "0.05"},
       true,
       ""},
      {"OneReplyInTwentyLate",
       {"--modbus-late-every", "20", "--modbus-late-s", "0.7"},
       true,
       "",
       UnitLine::kPty,
       "",
       false,
       false,
       kRetried,
       kLateBites},
      {"JitteredReplies", {"--modbus-jitter-s", "0.05"}, true, ""},
      {"LostWriteReplies",
       {"--modbus-lose-write-reply-every", kLoseWriteEvery},
       true,
       "",
       UnitLine::kPty,
       "",
       false,
       false,
       kHeartbeatLost,
       1},
      {"BusyWhileEnabling",
       {"--tt-busy", "3"},
       true,
       "",
       UnitLine::kPty,
       "",
       false,
       false,
       kBusy,
       3},
      {"EnableFails", {"--tt-enable-fails"}, false, "server device failure (Modbus exception 4)"},
      {"RebootMidScheme",
       {"--tt-reboot-at", at(kMidSchemeQuickWatch), "--tt-reboot-s", "1"},
       false,
       "remote control lost"},
      // Silent for 3 s: twice the 1.5 s in which hilt gives up on a silent controller (3 attempts
      // of 0.5 s); the run's safe stop ends once it answers again (4 s before: 7 s a cell).
      {"HalfOpenMidScheme",
       {"--tt-half-open-at", at(kMidSchemeQuickWatch), "--tt-reboot-s", "3"},
       false,
       ""},
      {"AmplifierFaultMidScheme",
       {"--tt-fault-at", at(kMidSchemeQuickWatch)},
       false,
       "controller fault 5"},
      {"EmergencyStopMidScheme",
       {"--tt-estop-at", at(kMidSchemeQuickWatch)},
       false,
       "emergency stop active"},
      // The controller over Modbus RTU on a pty, where RTU has its own failure (no transaction
      // id: a late reply must never be taken for the next request's).
      {"RtuAmplifierFaultMidScheme",
       {"--tt-fault-at", at(kMidSchemeQuickWatch)},
       false,
       "controller fault 5",
       UnitLine::kPty,
       "",
       false,
       true},
      // The unit's side (drills 9-11).
      {"UnitLineLostPtyMidScheme",
       {"--unit-line-drop-at", at(kMidSchemeQuickWatch), "--unit-line-down-s", "2"},
       false,
       "unit link lost",
       UnitLine::kPtyByIdLink,
       "link_lost"},
      {"UnitLineLostTcpMidScheme",
       {"--unit-line-drop-at", at(kMidSchemeQuickWatch), "--unit-line-down-s", "2"},
       false,
       "unit link lost",
       UnitLine::kTcp,
       "link_lost"},
      {"UnitRestartMidScheme",
       {"--unit-restart-at", at(kMidSchemeQuickWatch)},
       false,
       "the unit restarted",
       UnitLine::kPty,
       "unit_restart"},
      {"GarbageBurstMidScheme",
       {"--unit-garbage-at", at(kMidSchemeQuickWatch), "--unit-garbage-bytes", "32"},
       true,
       "",
       UnitLine::kPty,
       "",
       true},
      {"NavInvalidMidScheme",
       {"--unit-nav-invalid-at", at(kMidSchemeQuickWatch), "--unit-nav-invalid-s", "1"},
       true,
       ""},
  };
  return d;
}

class DrillMatrixTest : public HiltSimRunTest, public ::testing::WithParamInterface<Drill> {
 protected:
  std::vector<std::string> extra_sim_args() const override { return GetParam().sim_args; }
  UnitLine unit_line() const override { return GetParam().line; }
  bool table_over_rtu() const override { return GetParam().rtu; }
  double time_scale() const override {
    return GetParam().bites > 0 ? kReplyDrillTimeScale : kTimeScale;
  }
  bool quick_foreign_master_watch() const override {
    return GetParam().bites == 0 && !GetParam().full;
  }
};

double measured(const db::RunRecord& r, const std::string& name) {
  for (const db::StepRecord& s : r.steps)
    if (s.name == "estimate")
      for (const db::MeasurementRecord& m : s.measurements)
        if (m.measurement.name == name) return m.measurement.value;
  return std::nan("");
}

TEST_P(DrillMatrixTest, EndsPassOrAbortedSafely) {
  const Drill& drill = GetParam();
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::string> args = run_args();
  if (!drill.full) args[2] = kCiDrill;
  args.insert(args.begin() + 1, {"--log-level", "debug"});
  ChildProcess run(args);
  const std::optional<int> code = run.wait(kCellBound);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  RecordProperty("wall_s", std::to_string(wall_s));
  ASSERT_TRUE(code) << drill.name << ": hilt run hung (no end within the bound)";
  const std::string out = run.out();
  db::ResultsStore store = db::ResultsStore::open(db_);
  const std::vector<db::RunSummary> runs = store.history();
  ASSERT_EQ(runs.size(), 1u) << out << run.err();
  const db::RunRecord record = store.run(runs[0].id);
  const std::size_t bites = drill.bite.empty() ? 0 : testing::occurrences(run.err(), drill.bite);
  std::cerr << "[drill " << drill.name << "] exit " << *code << " after " << wall_s
            << " s: " << to_string(record.summary.status) << " " << record.summary.reason
            << " (drill seen in the log " << bites << " times)\n";
  if (drill.passes) {
    EXPECT_EQ(*code, 0) << out << run.err();
    EXPECT_EQ(record.summary.status, RunStatus::kPassed) << record.summary.reason;
    EXPECT_NEAR(measured(record, "dt_ge_s"), kTrueDtGe, kDtGeTolS);
    EXPECT_NEAR(measured(record, "dt_ga_s"), kTrueDtGa, kDtGaTolS);
  } else {
    EXPECT_EQ(*code, 2) << out << run.err();
    EXPECT_EQ(record.summary.status, RunStatus::kAborted);
    EXPECT_THAT(record.summary.reason, HasSubstr(drill.cause)) << record.summary.reason;
    if (drill.name.ends_with("MidScheme")) {  // the drill landed where it was scheduled
      EXPECT_THAT(record.summary.reason, HasSubstr(kInTheScheme)) << record.summary.reason;
    }
    // The table stands, and stays standing: nothing is commanded after the abort.
    expect_table_stopped_for_good();
  }
  // Every capture on disk is the one recorded (size and sha256); the sidecars say what happened.
  std::set<std::string> events;
  std::uint64_t crc_errors = 0, bytes_skipped = 0;
  for (const db::ArtifactRecord& a : record.artifacts) {
    if (a.artifact.kind != "capture") continue;
    ASSERT_TRUE(std::filesystem::exists(a.artifact.path)) << a.artifact.path;
    EXPECT_EQ(a.artifact.sha256, sha256_file_hex(a.artifact.path)) << a.artifact.path;
    const auto sidecar = std::filesystem::path(a.artifact.path).replace_extension(".json");
    const nlohmann::json j = nlohmann::json::parse(std::ifstream(sidecar));
    for (const nlohmann::json& e : j.value("link_events", nlohmann::json::array()))
      events.insert(e.at("kind").get<std::string>());
    crc_errors += j.at("stats").at("frames").at("crc_errors").get<std::uint64_t>();
    bytes_skipped += j.at("stats").at("frames").at("bytes_skipped").get<std::uint64_t>();
  }
  if (!drill.event.empty()) {
    EXPECT_TRUE(events.count(drill.event)) << drill.event;
  }
  if (!drill.bite.empty()) {
    EXPECT_GE(bites, drill.bites) << drill.bite;
  }
  if (drill.crc_errors) {
    EXPECT_GE(crc_errors, 1u);
    EXPECT_GE(bytes_skipped, 32u);
  }
}

std::string drill_name(const ::testing::TestParamInfo<Drill>& info) { return info.param.name; }

// Over RTU these two ended ABORTED where Modbus TCP passed, until the client resynchronised the
// line with an echoed heartbeat write instead of a response timeout of silence: late replies
// aborted the enable ("the controller did not report remote control enabled"), lost write
// replies let the controller's 1 s watchdog expire mid-scheme (fault 7).
const std::vector<Drill>& rtu_recovery_drills() {
  static const std::vector<Drill> d = {
      {"RtuOneReplyInTwentyLate",
       {"--modbus-late-every", "20", "--modbus-late-s", "0.7"},
       true,
       "",
       UnitLine::kPty,
       "",
       false,
       true,
       kRetried,
       kLateBites},
      // The one whole ci-acceptance over RTU.
      {"RtuLostWriteReplies",
       {"--modbus-lose-write-reply-every", kLoseWriteEvery},
       true,
       "",
       UnitLine::kPty,
       "",
       false,
       true,
       kHeartbeatLost,
       1,
       true},
  };
  return d;
}

INSTANTIATE_TEST_SUITE_P(RtuRecovery, DrillMatrixTest, ::testing::ValuesIn(rtu_recovery_drills()),
                         drill_name);

INSTANTIATE_TEST_SUITE_P(Drills, DrillMatrixTest, ::testing::ValuesIn(drills()), drill_name);

}  // namespace
}  // namespace hilt
