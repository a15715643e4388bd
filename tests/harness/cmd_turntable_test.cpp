// `hilt turntable` as a process against the simulated table's Modbus server over loopback TCP:
// moves, JSON status, limits refused before any write, Ctrl-C stops and disables, kill -9 leaves
// the table to its watchdog, a dead controller is a clear error.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "../turntable/served_table.hpp"

extern char** environ;

namespace hilt::harness {
namespace {

using ::testing::HasSubstr;
using turntable::testing::ServedTable;
namespace fs = std::filesystem;

constexpr const char* kHilt = HILT_BINARY_DIR "/harness/hilt";
constexpr double kAngleTolDeg = 2e-3;

class Dir {
 public:
  Dir() {
    char tmpl[] = "/tmp/hilt-cmd-turntable-XXXXXX";
    path_ = mkdtemp(tmpl);
  }
  ~Dir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string station_for(int port,
                        const std::string& limits = "{max_rate_dps: 100, max_accel_dps2: 200}") {
  return "station: test\nturntable:\n  type: modbus_tcp\n  host: 127.0.0.1\n  port: " +
         std::to_string(port) +
         "\n  map: TT-MB-1\nunit:\n  link: sim\nsite: {latitude_deg: 45, longitude_deg: 7, "
         "height_m: 0, "
         "table_zero_azimuth_deg: 20}\nlimits:\n  outer: " +
         limits + "\n  middle: " + limits + "\n  inner: " + limits + "\n";
}

class Process {
 public:
  Process(const Dir& dir, std::vector<std::string> args)
      : out_(dir.path() / "out"), err_(dir.path() / "err") {
    args.insert(args.begin(), kHilt);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    EXPECT_EQ(posix_spawn(&pid_, kHilt, &actions, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&actions);
  }
  ~Process() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      wait();
    }
  }
  int wait() {
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  void signal(int number) { kill(pid_, number); }
  std::string out() const { return read_file(out_); }
  std::string err() const { return read_file(err_); }

 private:
  fs::path out_, err_;
  pid_t pid_ = -1;
};

template <class F>
bool eventually(F f, double timeout_s = 5.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (f()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return f();
}

TEST(CmdTurntable, MoveThenStopsAndDisables) {
  ServedTable table;
  Dir dir;
  std::ofstream(dir.path() / "st.yaml") << station_for(table.server().port());
  Process p(dir, {"turntable", "--station", (dir.path() / "st.yaml").string(), "move", "outer",
                  "30", "--rate", "50", "--accel", "100"});
  ASSERT_EQ(p.wait(), 0) << p.err();
  EXPECT_NEAR(table.axis(0).angle_deg, 30, kAngleTolDeg);
  EXPECT_FALSE(table.server().remote_enabled());
  EXPECT_THAT(p.err(), HasSubstr("in position: outer   30.0000°"));
  EXPECT_THAT(p.err(), HasSubstr("safe stop (end of hilt turntable move)"));
}

TEST(CmdTurntable, EnuUsesTheTableZeroAzimuthAndStatusJson) {
  ServedTable table({}, 10.0, 20.0);
  Dir dir;
  std::ofstream(dir.path() / "st.yaml") << station_for(table.server().port());
  const std::string st = (dir.path() / "st.yaml").string();
  Process p(dir, {"turntable", "--station", st, "enu", "--rate", "50", "--accel", "100"});
  ASSERT_EQ(p.wait(), 0) << p.err();
  EXPECT_NEAR((table.C_b_n() - Eigen::Matrix3d::Identity()).norm(), 0, 1e-4);
  Process s(dir, {"turntable", "--station", st, "status", "--json"});
  ASSERT_EQ(s.wait(), 0) << s.err();
  const auto j = nlohmann::json::parse(s.out());
  EXPECT_NEAR(j["axes"][0]["position_deg"].get<double>(), 340.0, kAngleTolDeg);
  EXPECT_EQ(j["remote_enabled"], false);
  EXPECT_EQ(j["fault_code"], 0);
}

TEST(CmdTurntable, LimitsRefusedBeforeAnyWrite) {
  ServedTable table;
  Dir dir;
  std::ofstream(dir.path() / "st.yaml")
      << station_for(table.server().port(), "{max_rate_dps: 20, max_accel_dps2: 20}");
  Process p(dir, {"turntable", "--station", (dir.path() / "st.yaml").string(), "move", "outer",
                  "30", "--rate", "50"});
  EXPECT_EQ(p.wait(), 2);
  EXPECT_THAT(p.err(), HasSubstr("hilt turntable: error: move axis outer: rate 50 deg/s exceeds "
                                 "the station limit 20 deg/s"));
  EXPECT_EQ(table.server().write_requests(), 0u);
}

TEST(CmdTurntable, CtrlCStopsAndDisables) {
  ServedTable table;
  Dir dir;
  std::ofstream(dir.path() / "st.yaml") << station_for(table.server().port());
  Process p(dir, {"turntable", "--station", (dir.path() / "st.yaml").string(), "rate", "inner",
                  "20", "--accel", "100"});
  ASSERT_TRUE(eventually([&] { return std::abs(table.axis(2).rate_dps - 20) < 1e-6; }));
  p.signal(SIGINT);
  EXPECT_EQ(p.wait(), 0);
  EXPECT_FALSE(table.server().remote_enabled());
  EXPECT_TRUE(eventually([&] { return table.axis(2).rate_dps == 0; }, 1.0));
  EXPECT_EQ(table.server().fault_code(), 0);  // stopped by the harness, not by the watchdog
  EXPECT_THAT(p.err(), HasSubstr("SIGINT"));
  EXPECT_THAT(p.err(), HasSubstr("remote control disabled"));
}

TEST(CmdTurntable, KillNineLeavesTheTableToItsWatchdog) {
  ServedTable table;
  Dir dir;
  std::ofstream(dir.path() / "st.yaml") << station_for(table.server().port());
  Process p(dir, {"turntable", "--station", (dir.path() / "st.yaml").string(), "rate", "outer",
                  "10", "--accel", "100"});
  ASSERT_TRUE(eventually([&] { return std::abs(table.axis(0).rate_dps - 10) < 1e-6; }));
  p.signal(SIGKILL);
  p.wait();
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(eventually([&] { return table.server().fault_code() == 7; }, 3.0));
  const double trip_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(trip_s, 1.3);
  EXPECT_TRUE(eventually([&] { return table.axis(0).rate_dps == 0; }, 1.0));
}

TEST(CmdTurntable, DeadControllerIsAClearErrorWithinSeconds) {
  int port = 0;
  {
    ServedTable gone;
    port = gone.server().port();
  }
  Dir dir;
  std::ofstream(dir.path() / "st.yaml") << station_for(port);
  const auto t0 = std::chrono::steady_clock::now();
  Process p(dir, {"turntable", "--station", (dir.path() / "st.yaml").string(), "status"});
  EXPECT_EQ(p.wait(), 2);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 3.0);
  EXPECT_THAT(
      p.err(),
      HasSubstr("hilt turntable: error: connect: read status (register 0): Connection refused"));
}

TEST(CmdTurntable, BadStationFileNamesTheLine) {
  Dir dir;
  std::ofstream(dir.path() / "st.yaml") << "station: x\nturntable: {type: modbus_tcp, hots: a}\n";
  Process p(dir, {"turntable", "--station", (dir.path() / "st.yaml").string(), "status"});
  EXPECT_EQ(p.wait(), 2);
  EXPECT_THAT(p.err(), HasSubstr("st.yaml:2:"));
  EXPECT_THAT(p.err(), HasSubstr("unknown field 'hots' in turntable"));
}

}  // namespace
}  // namespace hilt::harness
