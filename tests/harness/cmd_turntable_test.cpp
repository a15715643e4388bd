// `hilt turntable` as a process against the simulated table's Modbus server over loopback TCP:
// moves, JSON status, limits refused before any write, Ctrl-C stops and disables, kill -9 leaves
// the table to its watchdog, a dead controller is a clear error.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../turntable/served_table.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/eventually.hpp"
#include "tests/support/foreign_master_watch.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt::cli {
namespace {

using hilt::testing::eventually;
using ::testing::HasSubstr;
using turntable::testing::ServedTable;
namespace fs = std::filesystem;
using namespace std::chrono_literals;

constexpr double kAngleTolDeg = 2e-3;

using hilt::testing::TempDir;

// The served table has no other host: enabling watches for one kQuickWatchMs.
std::string station_for(int port,
                        const std::string& limits = "{max_rate_dps: 100, max_accel_dps2: 200}") {
  return "station: test\nturntable:\n  type: modbus_tcp\n  host: 127.0.0.1\n  port: " +
         std::to_string(port) + "\n  map: TT-MB-1\n  foreign_master_watch_ms: " +
         std::to_string(hilt::testing::kQuickWatchMs) +
         "\nunit:\n  link: sim\n"
         "site: {latitude_deg: 45, longitude_deg: 7, "
         "height_m: 0, "
         "table_zero_azimuth_deg: 20}\nlimits:\n  outer: " +
         limits + "\n  middle: " + limits + "\n  inner: " + limits + "\n";
}

// `hilt ARGS` as a child process; wait() gives its exit code (-1: still running after 30 s).
class Process : public hilt::testing::ChildProcess {
 public:
  explicit Process(std::vector<std::string> args) : ChildProcess(HILT_EXE, std::move(args)) {}
  int wait() { return ChildProcess::wait(30s).value_or(-1); }
};

TEST(CmdTurntable, MoveThenStopsAndDisables) {
  ServedTable table;
  TempDir dir;
  std::ofstream(dir.path() / "st.yaml") << station_for(table.server().port());
  Process p({"turntable", "--station", (dir.path() / "st.yaml").string(), "move", "outer", "30",
             "--rate", "50", "--accel", "100"});
  ASSERT_EQ(p.wait(), 0) << p.err();
  EXPECT_NEAR(table.axis(0).angle_deg, 30, kAngleTolDeg);
  EXPECT_FALSE(table.server().remote_enabled());
  EXPECT_THAT(p.err(), HasSubstr("in position: outer   30.0000°"));
  EXPECT_THAT(p.err(), HasSubstr("safe stop (end of hilt turntable move)"));
}

TEST(CmdTurntable, EnuUsesTheTableZeroAzimuthAndStatusJson) {
  ServedTable table({}, 10.0, 20.0);
  TempDir dir;
  std::ofstream(dir.path() / "st.yaml") << station_for(table.server().port());
  const std::string st = (dir.path() / "st.yaml").string();
  Process p({"turntable", "--station", st, "enu", "--rate", "50", "--accel", "100"});
  ASSERT_EQ(p.wait(), 0) << p.err();
  EXPECT_NEAR((table.C_b_n() - Eigen::Matrix3d::Identity()).norm(), 0, 1e-4);
  Process s({"turntable", "--station", st, "status", "--json"});
  ASSERT_EQ(s.wait(), 0) << s.err();
  const auto j = nlohmann::json::parse(s.out());
  EXPECT_NEAR(j["axes"][0]["position_deg"].get<double>(), 340.0, kAngleTolDeg);
  EXPECT_EQ(j["remote_enabled"], false);
  EXPECT_EQ(j["fault_code"], 0);
}

TEST(CmdTurntable, LimitsRefusedBeforeAnyWrite) {
  ServedTable table;
  TempDir dir;
  std::ofstream(dir.path() / "st.yaml")
      << station_for(table.server().port(), "{max_rate_dps: 20, max_accel_dps2: 20}");
  Process p({"turntable", "--station", (dir.path() / "st.yaml").string(), "move", "outer", "30",
             "--rate", "50"});
  EXPECT_EQ(p.wait(), 2);
  EXPECT_THAT(p.err(), HasSubstr("hilt turntable: error: move axis outer: rate 50 deg/s exceeds "
                                 "the station limit 20 deg/s"));
  EXPECT_EQ(table.server().write_requests(), 0u);
}

TEST(CmdTurntable, CtrlCStopsAndDisables) {
  ServedTable table;
  TempDir dir;
  std::ofstream(dir.path() / "st.yaml") << station_for(table.server().port());
  Process p({"turntable", "--station", (dir.path() / "st.yaml").string(), "rate", "inner", "20",
             "--accel", "100"});
  ASSERT_TRUE(eventually([&] { return std::abs(table.axis(2).rate_dps - 20) < 1e-6; })) << p.err();
  p.signal(SIGINT);
  EXPECT_EQ(p.wait(), 0);
  EXPECT_FALSE(table.server().remote_enabled());
  EXPECT_TRUE(eventually([&] { return table.axis(2).rate_dps == 0; }, 1s));
  EXPECT_EQ(table.server().fault_code(), 0);  // stopped by the harness, not by the watchdog
  EXPECT_THAT(p.err(), HasSubstr("SIGINT"));
  EXPECT_THAT(p.err(), HasSubstr("remote control disabled"));
}

TEST(CmdTurntable, KillNineLeavesTheTableToItsWatchdog) {
  ServedTable table;
  TempDir dir;
  std::ofstream(dir.path() / "st.yaml") << station_for(table.server().port());
  Process p({"turntable", "--station", (dir.path() / "st.yaml").string(), "rate", "outer", "10",
             "--accel", "100"});
  ASSERT_TRUE(eventually([&] { return std::abs(table.axis(0).rate_dps - 10) < 1e-6; }));
  p.signal(SIGKILL);
  p.wait();
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(eventually([&] { return table.server().fault_code() == 7; }, 3s));
  const double trip_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(trip_s, 1.3);
  EXPECT_TRUE(eventually([&] { return table.axis(0).rate_dps == 0; }, 1s));
}

TEST(CmdTurntable, DeadControllerIsAClearErrorWithinSeconds) {
  int port = 0;
  {
    ServedTable gone;
    port = gone.server().port();
  }
  TempDir dir;
  std::ofstream(dir.path() / "st.yaml") << station_for(port);
  const auto t0 = std::chrono::steady_clock::now();
  Process p({"turntable", "--station", (dir.path() / "st.yaml").string(), "status"});
  EXPECT_EQ(p.wait(), 2);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 3.0);
  EXPECT_THAT(
      p.err(),
      HasSubstr("hilt turntable: error: connect: read status (register 0): Connection refused"));
}

TEST(CmdTurntable, BadStationFileNamesTheLine) {
  TempDir dir;
  std::ofstream(dir.path() / "st.yaml") << "station: x\nturntable: {type: modbus_tcp, hots: a}\n";
  Process p({"turntable", "--station", (dir.path() / "st.yaml").string(), "status"});
  EXPECT_EQ(p.wait(), 2);
  EXPECT_THAT(p.err(), HasSubstr("st.yaml:2:"));
  EXPECT_THAT(p.err(), HasSubstr("unknown field 'hots' in turntable"));
}

}  // namespace
}  // namespace hilt::cli
