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

#include "child_process.hpp"
#include "core/sha256.hpp"
#include "db/results_store.hpp"
#include "harness/station/station.hpp"
#include "turntable/modbus_turntable.hpp"

namespace hilt {
namespace {

using testing::ChildProcess;
using ::testing::HasSubstr;

const std::string kHilt = std::string(HILT_BINARY_DIR) + "/harness/hilt";
constexpr double kTimeScale = 50;  // rig seconds per wall second in hilt sim
constexpr int kWatchdogFault = 7;  // TT-MB-1 fault code

// A free loopback TCP port (bound and released; good enough for a test).
int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  socklen_t len = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  ::close(fd);
  return ntohs(addr.sin_port);
}

bool port_open(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
  ::close(fd);
  return ok;
}

class HiltSimRunTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kHilt)) GTEST_SKIP() << "no hilt executable at " << kHilt;
    dir_ = std::filesystem::temp_directory_path() /
           ("hilt_sim_link_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    port_ = free_port();
    std::vector<std::string> sim_args{kHilt,
                                      "sim",
                                      "--rins-pty",
                                      "--modbus-port",
                                      std::to_string(port_),
                                      "--time-scale",
                                      std::to_string(kTimeScale),
                                      "--lat",
                                      "40",
                                      "--lon",
                                      "116",
                                      "--height",
                                      "50",
                                      "--encoder-delay",
                                      "3.5e-4",
                                      "--accel-delay",
                                      "5.2e-4"};
    for (const std::string& a : extra_sim_args()) sim_args.push_back(a);
    sim_ = std::make_unique<ChildProcess>(sim_args);
    const std::optional<std::string> pty = sim_->read_line(10.0);
    ASSERT_TRUE(pty) << "hilt sim printed no device path";
    pty_ = *pty;
    ASSERT_THAT(pty_, HasSubstr("/dev/pts/"));
    for (int i = 0; i < 200 && !port_open(port_); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(25));
    ASSERT_TRUE(port_open(port_)) << "no Modbus server on port " << port_;
    station_ = dir_ / "station.yaml";
    std::ofstream(station_) << "station: hilt-sim-test\n"
                               "description: hilt sim over Modbus TCP and a pty\n"
                               "turntable:\n  type: modbus_tcp\n  host: 127.0.0.1\n  port: "
                            << port_
                            << "\n  unit_id: 1\n  timeout_ms: 500\n  retries: 2\n  map: TT-MB-1\n"
                               "unit:\n  link: serial:"
                            << pty_
                            << "?baud=460800\n"
                               "site:\n  latitude_deg: 40.0\n  longitude_deg: 116.0\n"
                               "  height_m: 50.0\n  table_zero_azimuth_deg: 0.0\n"
                               "limits:\n  outer: {max_rate_dps: 60, max_accel_dps2: 100}\n"
                               "  middle: {max_rate_dps: 60, max_accel_dps2: 100}\n"
                               "  inner: {max_rate_dps: 60, max_accel_dps2: 100}\n";
    db_ = dir_ / "hilt.db";
  }
  void TearDown() override {
    if (sim_) {
      sim_->signal(SIGTERM);
      sim_->wait(5.0);
    }
    sim_.reset();
    std::filesystem::remove_all(dir_);
  }

  virtual std::vector<std::string> extra_sim_args() const { return {}; }

  std::vector<std::string> run_args() const {
    return {kHilt,  "run",        "ci-acceptance", "--station", station_.string(),
            "--db", db_.string(), "--unit",        "SN-LINK-1", "--operator",
            "ci",   "--yes"};
  }

  std::filesystem::path dir_, station_, db_;
  int port_ = 0;
  std::string pty_;
  std::unique_ptr<ChildProcess> sim_;
};

TEST_F(HiltSimRunTest, CiAcceptancePassesOverModbusAndAPty) {
  ChildProcess run(run_args());
  const std::string out = run.read_all(240.0);
  const std::optional<int> code = run.wait(10.0);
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
  // Wait until the scheme step (index 2) is running, then a little more.
  bool in_scheme = false;
  for (int i = 0; i < 600 && !in_scheme; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (!std::filesystem::exists(db_)) continue;
    try {
      db::OpenOptions options;
      options.create_if_missing = false;
      options.recover_interrupted = false;
      db::ResultsStore store = db::ResultsStore::open(db_, options);
      const std::vector<db::RunSummary> runs = store.history();
      if (runs.empty()) continue;
      in_scheme = store.run(runs[0].id).steps.size() >= 3;
    } catch (const db::DbError&) {
    }
  }
  ASSERT_TRUE(in_scheme) << "the run never reached its scheme step";
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  run.signal(SIGKILL);
  ASSERT_EQ(run.wait(5.0), 128 + SIGKILL);

  // The table of hilt sim stops on its watchdog once the heartbeats stop.
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const harness::Station station = harness::load_station(station_);
  turntable::ModbusTurntable table(harness::modbus_options(station));
  table.connect();
  const turntable::TurntableStatus status = table.status();
  EXPECT_EQ(status.fault_code, kWatchdogFault);
  EXPECT_FALSE(status.any_moving);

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
  EXPECT_GT(std::filesystem::file_size(capture), 88u * 200 * 10);  // > 10 s of rig time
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

// A controller that answers every request 0.4 s late makes connecting to the table (at the first
// step) last seconds. A SIGINT then, with SIGINT inherited ignored as in a shell's background job,
// is not lost: the run is aborted at that step, recorded, and the table has not moved.
class HiltSimSlowControllerTest : public HiltSimRunTest {
 protected:
  std::vector<std::string> extra_sim_args() const override {
    return {"--modbus-response-delay", "0.4"};
  }
};

TEST_F(HiltSimSlowControllerTest, SigintWhileConnectingAbortsTheFirstStepWithoutMotion) {
  ChildProcess run(run_args(), /*capture_stderr=*/true, /*ignore_sigint=*/true);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  run.signal(SIGINT);
  const std::string out = run.read_all(60.0);
  const std::optional<int> code = run.wait(10.0);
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
  turntable::ModbusTurntable table(harness::modbus_options(harness::load_station(station_)));
  table.connect();
  const turntable::TurntableStatus status = table.status();
  EXPECT_FALSE(status.any_moving);
  for (const auto& axis : status.axes) {  // still where hilt sim started it
    EXPECT_LT(std::min(axis.position_deg, 360.0 - axis.position_deg), 1e-6);
  }
}

}  // namespace
}  // namespace hilt
