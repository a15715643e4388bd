// hilt run against `hilt sim` as separate hardware: the table over real Modbus TCP (libmodbus on
// loopback), the unit over a real pseudo-terminal, both processes real executables. The CI-sized
// acceptance procedure passes; kill -9 of hilt run in the middle of a scheme leaves an interrupted
// run with its completed steps, and the table of hilt sim stopped on its watchdog.
#include <arpa/inet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <thread>

#include "core/sha256.hpp"
#include "db/results_store.hpp"
#include "harness/station/station.hpp"
#include "tests/integration/hilt_sim_fixture.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/eventually.hpp"
#include "tests/support/temp_dir.hpp"
#include "turntable/modbus_turntable.hpp"

namespace hilt {
namespace {

TEST_F(HiltSimRunTest, CiAcceptancePassesOverModbusAndAPty) {
  ChildProcess run(run_args());
  const std::optional<int> code = run.wait(240s);
  const std::string out = run.out();
  ASSERT_TRUE(code) << "hilt run did not finish";
  EXPECT_EQ(*code, 0) << out;
  EXPECT_THAT(out, HasSubstr("\nPASS\n"));
  db::ResultsStore store = db::ResultsStore::open(db_);
  const std::vector<db::RunSummary> runs = store.history();
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].status, RunStatus::kPassed);
  EXPECT_EQ(runs[0].unit_serial, "SN-LINK-1");
  EXPECT_EQ(runs[0].station_name, "hilt-sim-test");
  EXPECT_EQ(runs[0].fail_count, 0);
}

TEST_F(HiltSimRunTest, KillNineInASchemeLeavesAnInterruptedRunAndAStoppedTable) {
  ChildProcess run(run_args());
  // Wait until the scheme step (index 2) is running and its capture file (the first run's) holds
  // more than 10 s of rig time.
  ASSERT_TRUE(eventually([&] { return steps_recorded(db_).value_or(0) >= 3; }, 30s, 50ms))
      << "the run never reached its scheme step: " << run.err();
  const std::filesystem::path first_capture = dir_ / "hilt-runs" / "run-1" / "capture.rins";
  constexpr std::uintmax_t kTenRigSeconds = 88u * 200 * 10;
  ASSERT_TRUE(eventually(
      [&] {
        std::error_code ec;
        return std::filesystem::file_size(first_capture, ec) > kTenRigSeconds && !ec;
      },
      30s, 20ms))
      << first_capture;
  run.signal(SIGKILL);
  ASSERT_EQ(run.wait(5s), 128 + SIGKILL);

  // The table of hilt sim stops on its watchdog once the heartbeats stop.
  const station::Station station = station::load_station(station_);
  turntable::ModbusTurntable table(station::modbus_options(station));
  table.connect();
  turntable::TurntableStatus status;
  EXPECT_TRUE(eventually(
      [&] {
        status = table.status();
        return status.fault_code == kWatchdogFault && !status.any_moving;
      },
      5s, 20ms))
      << "fault " << status.fault_code << ", moving " << status.any_moving;

  // At the next open the run is interrupted, with its completed steps and measurements.
  db::ResultsStore store = db::ResultsStore::open(db_);
  ASSERT_EQ(store.open_report().interrupted_runs.size(), 1u);
  const db::RunRecord record = store.run(store.open_report().interrupted_runs[0]);
  EXPECT_EQ(record.summary.status, RunStatus::kInterrupted);
  ASSERT_GE(record.steps.size(), 3u);
  EXPECT_EQ(record.steps[0].status, StepStatus::kPassed);  // attitude, verified
  EXPECT_EQ(record.steps[0].measurements.size(), 3u);
  EXPECT_EQ(record.steps[1].status, StepStatus::kDone);  // navigation reset
  // The capture file of the interrupted scheme is on disk with what arrived before the kill.
  const std::filesystem::path capture =
      dir_ / "hilt-runs" / ("run-" + std::to_string(record.summary.id)) / "capture.rins";
  ASSERT_TRUE(std::filesystem::exists(capture));
  EXPECT_GT(std::filesystem::file_size(capture), kTenRigSeconds);
  // And the record names it: begun when it opened, marked incomplete, with the size and sha256
  // of what is on disk as the recovery found it.
  ASSERT_EQ(record.artifacts.size(), 1u);
  const db::Artifact& artifact = record.artifacts[0].artifact;
  EXPECT_EQ(artifact.kind, "capture");
  EXPECT_EQ(std::filesystem::path(artifact.path), std::filesystem::absolute(capture));
  EXPECT_FALSE(artifact.complete);
  EXPECT_EQ(artifact.size_bytes, static_cast<std::int64_t>(std::filesystem::file_size(capture)));
  EXPECT_EQ(artifact.sha256, sha256_file_hex(capture));
}

// A controller that answers every request 0.2 s late (within the 0.5 s timeout) makes connecting
// to the table (at the first step) last a second or more. A SIGINT then, with SIGINT inherited
// ignored as in a shell's background job, is not lost: the run is aborted at that step, recorded,
// and the table has not moved. (At 0.4 s late the safe stop and the test's own reads took twice
// as long: 5.5 s in all.)
class HiltSimSlowControllerTest : public HiltSimRunTest {
 protected:
  std::vector<std::string> extra_sim_args() const override {
    return {"--modbus-response-delay", "0.2"};
  }
};

TEST_F(HiltSimSlowControllerTest, SigintWhileConnectingAbortsTheFirstStepWithoutMotion) {
  ChildProcess run(run_args(), {.merge_stderr = true, .ignore_sigint = true});
  // The first step (connecting to the table, a second or more at 0.2 s per request) has begun.
  ASSERT_TRUE(eventually([&] { return steps_recorded(db_).value_or(0) >= 1; }, 30s, 10ms))
      << run.out();
  run.signal(SIGINT);
  const std::optional<int> code = run.wait(60s);
  const std::string out = run.out();
  ASSERT_TRUE(code) << "hilt run did not end";
  EXPECT_EQ(*code, 2) << out;
  EXPECT_THAT(out, HasSubstr("interrupted by SIGINT"));
  db::ResultsStore store = db::ResultsStore::open(db_);
  const std::vector<db::RunSummary> runs = store.history();
  ASSERT_EQ(runs.size(), 1u) << out;
  EXPECT_EQ(runs[0].status, RunStatus::kAborted);
  const db::RunRecord record = store.run(runs[0].id);
  ASSERT_EQ(record.steps.size(), 1u);
  EXPECT_EQ(record.steps[0].status, StepStatus::kAborted);
  turntable::ModbusTurntable table(station::modbus_options(station::load_station(station_)));
  table.connect();
  const turntable::TurntableStatus status = table.status();
  EXPECT_FALSE(status.any_moving);
  for (const auto& axis : status.axes) {  // still where hilt sim started it
    EXPECT_LT(std::min(axis.position_deg, 360.0 - axis.position_deg), 1e-6);
  }
}

}  // namespace
}  // namespace hilt
