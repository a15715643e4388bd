// A batch against `hilt sim --units 3` behind real links (docs/batch.md): one Modbus TCP table,
// three units, each on its own line (serial streams over TCP: at this test's time scale of 50 a
// RINS-MB-1 unit would need ten thousand records a second of polling, more than Modbus TCP carries
// on this machine). When one socket's line is cut mid-scheme, only that unit's run aborts (with
// the reason), the other two pass with their own delays, and the table ends stopped.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <fstream>
#include <map>

#include "db/results_store.hpp"
#include "tests/integration/hilt_sim_fixture.hpp"

namespace hilt {
namespace {

using testing::ChildProcess;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

class HiltSimBatch : public ::testing::Test {
 protected:
  // hilt sim with three units and its station file; `drills` for unit B.
  void start(const std::vector<std::string>& drills) {
    std::vector<std::string> args{kHilt,           "sim", "--units",      "3", "--rins-tcp", "0",
                                  "--modbus-port", "0",   "--drill-unit", "B"};
    // The fixtures' world, each unit with its own encoder delay.
    for (const std::string& a : sim_world_args()) args.push_back(a);
    const auto delay = std::find(args.begin(), args.end(), "--encoder-delay");
    *std::next(delay) = "3.5e-4,2.0e-4,5.0e-4";
    args.insert(args.end(), drills.begin(), drills.end());
    sim_ = std::make_unique<ChildProcess>(args);
    std::vector<std::string> lines;
    for (int i = 0; i < 4; ++i) {  // A, B, C streams, the table
      const std::optional<std::string> line = sim_->read_line(10s);
      ASSERT_TRUE(line) << "hilt sim printed " << lines.size() << " lines: " << sim_->err();
      lines.push_back(*line);
    }
    ASSERT_THAT(lines[2], HasSubstr("tcp:127.0.0.1:"));
    ASSERT_THAT(lines[3], HasSubstr("modbus:127.0.0.1:"));
    const std::string table_port = lines[3].substr(lines[3].rfind(':') + 1);
    std::ofstream(dir_ / "station.yaml")
        << "station: sim-batch-test\nturntable:\n  type: modbus_tcp\n  host: 127.0.0.1\n  port: "
        << table_port << "\n  unit_id: 1\n  timeout_ms: 500\n  retries: 2\n  map: TT-MB-1\n"
        << "units:\n  - {socket: A, link: '" << lines[0] << "'}\n  - {socket: B, link: '"
        << lines[1] << "'}\n  - {socket: C, link: '" << lines[2] << "'}\n"
        << kSimSiteAndLimits;
  }
  void TearDown() override {
    if (sim_) {
      sim_->signal(SIGTERM);
      sim_->wait(5s);
    }
  }
  // hilt run of ci-drill (ci-acceptance's scheme and estimate) on the three sockets; its exit code
  // and output.
  std::pair<std::optional<int>, std::string> run_batch() {
    const std::string procedure = std::string(HILT_SOURCE_DIR) + "/tests/integration/ci-drill.yaml";
    ChildProcess run({kHilt, "run", procedure, "--station", (dir_ / "station.yaml").string(),
                      "--db", (dir_ / "hilt.db").string(), "--unit", "SB-1", "--unit", "SB-2",
                      "--unit", "SB-3", "--operator", "ci", "--yes"},
                     {.cwd = dir_});
    const std::optional<int> code = run.wait(180s);
    return {code, run.out() + run.err()};
  }
  std::map<std::string, db::RunRecord> runs_by_socket() {
    db::ResultsStore store = db::ResultsStore::open(dir_ / "hilt.db");
    std::map<std::string, db::RunRecord> runs;
    for (const db::RunSummary& s : store.history()) runs[s.socket] = store.run(s.id);
    return runs;
  }
  // The table as the server reports it after the batch: at rest and disabled.
  void expect_table_stopped() {
    turntable::ModbusTurntable table(
        station::modbus_options(station::load_station(dir_ / "station.yaml")));
    const turntable::TurntableStatus status = table.status();
    EXPECT_FALSE(status.any_moving);
    EXPECT_FALSE(status.remote_enabled);
  }
  static double estimate(const db::RunRecord& r, const std::string& name) {
    for (const db::StepRecord& s : r.steps)
      if (s.name == "estimate")
        for (const db::MeasurementRecord& m : s.measurements)
          if (m.measurement.name == name) return m.measurement.value;
    return -1;
  }

  testing::TempDir tmp_{"hilt-sim-batch"};
  const std::filesystem::path dir_ = tmp_.path();
  std::unique_ptr<ChildProcess> sim_;
};

TEST_F(HiltSimBatch, ALineCutOnOneSocketAbortsOnlyThatRun) {
  // B's line goes down mid-scheme and stays down.
  start({"--unit-line-drop-at", std::to_string(kMidScheme), "--unit-line-down-s", "3600"});
  if (HasFatalFailure()) return;
  const auto [code, out] = run_batch();
  ASSERT_TRUE(code) << "hilt run did not finish";
  EXPECT_EQ(*code, 2) << out;  // the batch's worst: an aborted run
  std::map<std::string, db::RunRecord> runs = runs_by_socket();
  ASSERT_EQ(runs.size(), 3u) << out;
  const db::RunRecord& b = runs.at("B");
  EXPECT_EQ(b.summary.status, RunStatus::kAborted);
  EXPECT_THAT(b.summary.reason, HasSubstr("(scheme"));
  EXPECT_THAT(b.summary.reason, HasSubstr("unit link lost"));
  for (const char* s : {"A", "C"}) {
    EXPECT_EQ(runs.at(s).summary.status, RunStatus::kPassed)
        << s << ": " << runs.at(s).summary.reason;
    EXPECT_EQ(runs.at(s).summary.batch_uuid, b.summary.batch_uuid);
  }
  EXPECT_NEAR(estimate(runs.at("A"), "dt_ge_s"), 3.5e-4, 5e-6);
  EXPECT_NEAR(estimate(runs.at("C"), "dt_ge_s"), 5.0e-4, 5e-6);  // its own unit
  EXPECT_EQ(estimate(runs.at("C"), "frame_loss_pct"), 0.0);
  // The table stopped and disabled once the last run let go of it.
  expect_table_stopped();
}

TEST_F(HiltSimBatch, ATableFaultMidSchemeAbortsEveryRunAndStopsTheTable) {
  start({"--tt-fault-at", std::to_string(kMidScheme)});
  if (HasFatalFailure()) return;
  const auto [code, out] = run_batch();
  ASSERT_TRUE(code) << "hilt run did not finish";
  EXPECT_EQ(*code, 2) << out;
  std::map<std::string, db::RunRecord> runs = runs_by_socket();
  ASSERT_EQ(runs.size(), 3u) << out;
  for (const auto& [socket, run] : runs) {
    EXPECT_EQ(run.summary.status, RunStatus::kAborted) << socket;
    EXPECT_THAT(run.summary.reason, HasSubstr("step 3 (scheme")) << socket;  // mid-scheme
    EXPECT_THAT(run.summary.reason, HasSubstr("turntable")) << socket << ": " << run.summary.reason;
  }
  expect_table_stopped();
}

}  // namespace
}  // namespace hilt
