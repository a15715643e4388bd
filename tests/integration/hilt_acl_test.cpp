// An ACL table end to end: `hilt sim --tt-protocol acl` as the controller (loopback TCP or a pty,
// prefixed or line replies), `hilt turntable` and `hilt run` as processes:
//  - `hilt turntable move inner 37.5` and `enu` land inside the window on every link and framing;
//  - `hilt run ci-acceptance` passes, the controller's *IDN? recorded with the run;
//  - a factory rate limit below the procedure's rate refuses the run before anything moves;
//  - an interlock fault mid-run aborts with the controller's text, the table left Off and open;
//  - kill -9 of `hilt run` mid-move: the keeper puts every axis Off within 2 s, and the run is
//    interrupted in the database at the next start.
#include <nlohmann/json.hpp>

#include "db/results_store.hpp"
#include "tests/integration/hilt_acl_sim_fixture.hpp"

namespace hilt {
namespace {

struct LineCase {
  AclLine line;
  std::string name;
};

class HiltAclTurntableCli : public HiltAclSimTest,
                            public ::testing::WithParamInterface<LineCase> {};

double inner_position(const std::string& status_json) {
  const nlohmann::json j = nlohmann::json::parse(status_json);
  return j.at("axes").at(2).at("position_deg").get<double>();
}

TEST_P(HiltAclTurntableCli, MoveInner37_5AndEnuLandInTheWindow) {
  start(GetParam().line);
  const auto move =
      testing::run_program({kHilt, "turntable", "--station", station_.string(), "move", "inner",
                            "37.5", "--rate", "30", "--accel", "60"});
  ASSERT_EQ(move.exit_code, 0) << move.out << move.err;
  const auto status = testing::run_program(
      {kHilt, "turntable", "--station", station_.string(), "status", "--json"});
  ASSERT_EQ(status.exit_code, 0) << status.err;
  EXPECT_NEAR(inner_position(status.out), 37.5, 0.002) << status.out;
  const auto enu = testing::run_program(
      {kHilt, "turntable", "--station", station_.string(), "enu", "--rate", "30", "--accel", "60"});
  ASSERT_EQ(enu.exit_code, 0) << enu.out << enu.err;
  const auto after = testing::run_program(
      {kHilt, "turntable", "--station", station_.string(), "status", "--json"});
  const nlohmann::json j = nlohmann::json::parse(after.out);
  for (int k = 0; k < 3; ++k) {
    const double p = j.at("axes").at(k).at("position_deg").get<double>();
    EXPECT_LT(std::min(p, 360 - p), 0.002) << after.out;
  }
  expect_table_safe();
}

INSTANTIATE_TEST_SUITE_P(Links, HiltAclTurntableCli,
                         ::testing::Values(LineCase{AclLine::kTcpPrefixed, "TcpPrefixed"},
                                           LineCase{AclLine::kTcpLine, "TcpLine"},
                                           LineCase{AclLine::kPtyPrefixed, "PtyPrefixed"},
                                           LineCase{AclLine::kPtyLine, "PtyLine"}),
                         [](const ::testing::TestParamInfo<LineCase>& i) { return i.param.name; });

class HiltAclRun : public HiltAclSimTest {};

TEST_F(HiltAclRun, CiAcceptancePassesAndRecordsTheControllersIdentity) {
  start(AclLine::kTcpPrefixed);
  ChildProcess run(run_args());
  const std::optional<int> code = run.wait(150s);
  ASSERT_TRUE(code) << "hilt run hung";
  EXPECT_EQ(*code, 0) << run.out() << run.err();
  db::ResultsStore store = db::ResultsStore::open(db_);
  const std::vector<db::RunSummary> runs = store.history();
  ASSERT_EQ(runs.size(), 1u);
  const db::RunRecord record = store.run(runs[0].id);
  EXPECT_EQ(record.summary.status, RunStatus::kPassed) << record.summary.reason;
  bool identity = false;
  for (const db::RunEventRecord& e : record.events)
    identity = identity || (e.event.kind == "start" &&
                            e.event.detail.find("*IDN? hilt sim,ACUTROL3000") != std::string::npos);
  EXPECT_TRUE(identity);
  expect_table_safe();
}

TEST_F(HiltAclRun, AFactoryRateLimitBelowTheProceduresRateRefusesBeforeAnythingMoves) {
  start(AclLine::kTcpPrefixed, {"--acl-factory-rate", "3:10"});
  ChildProcess run(run_args());
  const std::optional<int> code = run.wait(60s);
  ASSERT_TRUE(code);
  EXPECT_EQ(*code, 2) << run.out() << run.err();
  EXPECT_THAT(run.err(), HasSubstr("refused before anything moved"));
  EXPECT_THAT(run.err(), HasSubstr("inner rate 10 deg/s (station 60)"));
  EXPECT_THAT(run.err(), HasSubstr("max_rate_dps = 20 deg/s exceeds the station's inner-axis "
                                   "limit of 10 deg/s"));
  expect_table_safe();
  EXPECT_EQ(ask(":Read:Position? 1;Position? 2;Position? 3"),
            "0.00000;0.00000;0.00000");  // nothing moved
}

TEST_F(HiltAclRun, AnInterlockFaultMidRunAbortsWithTheControllersText) {
  start(AclLine::kTcpPrefixed, {"--tt-fault-at", std::to_string(kAclMidScheme)});
  ChildProcess run(run_args());
  const std::optional<int> code = run.wait(150s);
  ASSERT_TRUE(code);
  EXPECT_EQ(*code, 2) << run.out() << run.err();
  db::ResultsStore store = db::ResultsStore::open(db_);
  const db::RunRecord record = store.run(store.history().at(0).id);
  EXPECT_EQ(record.summary.status, RunStatus::kAborted);
  EXPECT_THAT(record.summary.reason, HasSubstr("axis inner (3) interlock Fault"));
  EXPECT_THAT(record.summary.reason, HasSubstr("Axis 3: hardware interlock INTLK1 open"));
  const std::vector<std::string> r = turntable::split_results(
      ask(":Mode? 1;:Mode? 2;:Mode? 3;:Interlock? 1;:Interlock? 2;:Utility:Lockout?"));
  ASSERT_EQ(r.size(), 6u);
  EXPECT_EQ(r[0] + r[1] + r[2], "OOO");
  EXPECT_EQ(r[3] + r[4], "OpenOpen");  // axis 3 stays Fault until an operator resets it
  EXPECT_EQ(r[5], "OFF");
}

TEST_F(HiltAclRun, KillDashNineMidMoveTheKeeperPutsEveryAxisOffWithinTwoSeconds) {
  start(AclLine::kTcpPrefixed, {}, 2.0);
  // A long slow move: the outer axis to heading 170 at 2 deg/s (85 s of rig time).
  const std::filesystem::path procedure = dir_ / "slow-move.yaml";
  std::ofstream(procedure) << "procedure: slow-move\nversion: \"1\"\nsteps:\n"
                              "  - attitude: {heading_deg: 170, pitch_deg: 0, roll_deg: 0, "
                              "max_rate_dps: 2, accel_dps2: 10, timeout_s: 600}\n";
  std::vector<std::string> args = run_args();
  args[2] = procedure.string();
  ChildProcess run(args);
  ASSERT_TRUE(eventually(
      [&] {
        const std::vector<std::string> r = turntable::split_results(ask(":Read:Rate? 1;:Mode? 1"));
        return r.size() == 2 && std::abs(turntable::parse_acl_number(r[0], "rate")) > 1.5;
      },
      60s, 50ms))
      << run.err();
  run.signal(SIGKILL);
  const auto killed = std::chrono::steady_clock::now();
  ASSERT_TRUE(eventually([&] { return ask(":Mode? 1;:Mode? 2;:Mode? 3") == "O;O;O"; }, 5s, 10ms));
  const double off_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  RecordProperty("keeper_time_to_off_s", std::to_string(off_s));
  std::cerr << "[keeper] every axis Off " << off_s << " s after kill -9 of hilt run\n";
  EXPECT_LT(off_s, 2.0);
  ASSERT_TRUE(eventually([&] { return ask(":Interlock? 1;:Interlock? 3") == "Open;Open"; }, 15s));
  ASSERT_TRUE(eventually(
      [&] {
        std::ifstream in(dir_ / "keeper.log");
        std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        return text.find("ended without a safe stop; every axis Off after") != std::string::npos &&
               text.find("interlocks open, lockout off") != std::string::npos;
      },
      15s));
  expect_table_safe();
  // The next start (any `hilt run`, here the store opened as it does) marks the run interrupted.
  db::ResultsStore store = db::ResultsStore::open(db_);
  EXPECT_EQ(store.run(store.history().at(0).id).summary.status, RunStatus::kInterrupted);
}

}  // namespace
}  // namespace hilt
