// `hilt capture` end to end: the hilt binary recording a socat pty pair and a loopback TCP port.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/sha256.hpp"
#include "rins_io/capture_reader.hpp"
#include "rins_io/codec.hpp"
#include "tcp_server.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/eventually.hpp"
#include "tests/support/file_contents.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt::rins_io {
namespace {

using namespace std::chrono_literals;
using hilt::testing::ChildProcess;
using hilt::testing::eventually;
namespace fs = std::filesystem;
using hilt::testing::read_bytes;
using hilt::testing::read_json;

std::vector<std::uint8_t> nav_frames(std::uint32_t first, int count) {
  std::vector<std::uint8_t> out;
  for (int i = 0; i < count; ++i) {
    encode(NavFrame{.counter = first + static_cast<std::uint32_t>(i), .heading_deg = i * 0.01},
           out);
  }
  return out;
}
::testing::AssertionResult appears(const fs::path& p) {
  return eventually([&] { return fs::exists(p); }, 5s);
}
// hilt capture has received `bytes` bytes: its progress line (once a second on stderr) says so.
::testing::AssertionResult received(const ChildProcess& hilt, std::size_t bytes) {
  const std::string progress = ", " + std::to_string(bytes) + " bytes\n";
  return eventually([&] { return hilt.err().find(progress) != std::string::npos; }, 10s);
}

class CaptureCommand : public ::testing::Test {
 protected:
  hilt::testing::TempDir tmp_{"hilt-capture-test"};
  const fs::path dir_ = tmp_.path();

  std::unique_ptr<ChildProcess> capture(std::vector<std::string> args) {
    args.insert(args.begin(), {HILT_EXE, "capture"});
    return std::make_unique<ChildProcess>(args);
  }
  // socat -d -d pty,raw,echo=0 pty,raw,echo=0, with the two ends linked at known paths.
  std::unique_ptr<ChildProcess> socat_pair() {
    auto socat = std::make_unique<ChildProcess>(std::vector<std::string>{
        "socat", "-d", "-d", "pty,raw,echo=0,link=" + (dir_ / "unit").string(),
        "pty,raw,echo=0,link=" + (dir_ / "host").string()});
    EXPECT_TRUE(appears(dir_ / "unit") && appears(dir_ / "host")) << socat->err();
    return socat;
  }
  // The unit's side of the pty pair: writes frames the way a unit would, a few at a time (a pty
  // write blocks while the other side has not read; nothing is lost).
  static void write_unit(const fs::path& unit, std::span<const std::uint8_t> bytes) {
    const int fd = ::open(unit.c_str(), O_RDWR | O_NOCTTY);
    ASSERT_GE(fd, 0);
    for (std::size_t at = 0; at < bytes.size(); at += 900) {
      const auto n = std::min<std::size_t>(900, bytes.size() - at);
      ASSERT_EQ(::write(fd, bytes.data() + at, n), static_cast<ssize_t>(n));
    }
    ::close(fd);
  }
};

TEST_F(CaptureCommand, RecordsASocatPtyPairForItsDuration) {
  if (!hilt::testing::program_on_path("socat")) GTEST_SKIP() << "socat is not installed";
  auto socat = socat_pair();
  const fs::path out = dir_ / "cap.rins";
  auto hilt = capture({"--link", "serial:" + (dir_ / "host").string() + "?baud=460800", "--out",
                       out.string(), "--duration", "2"});
  ASSERT_TRUE(appears(dir_ / "cap.json")) << hilt->err();  // link open, file created
  const auto frames = nav_frames(1000, 600);
  write_unit(dir_ / "unit", frames);
  ASSERT_EQ(hilt->wait(10s), 0) << hilt->err();
  EXPECT_TRUE(read_bytes(out) == frames);
  const auto j = read_json(dir_ / "cap.json");
  EXPECT_EQ(j.at("complete"), true);
  EXPECT_EQ(j.at("end_reason"), "duration reached");
  EXPECT_EQ(j.at("bytes"), frames.size());
  EXPECT_EQ(j.at("sha256").get<std::string>(), sha256_file_hex(out));
  EXPECT_EQ(j.at("link").at("baud"), 460800);
  EXPECT_EQ(j.at("stats").at("frames").at("nav"), 600);
  EXPECT_GE(j.at("duration_s").get<double>(), 1.9);
  EXPECT_NE(hilt->err().find("capture: "), std::string::npos);
  EXPECT_NE(hilt->err().find("600 NAV frames"), std::string::npos) << hilt->err();
  EXPECT_EQ(read_nav_capture(out).samples.back().counter, 1599);
}

TEST_F(CaptureCommand, CtrlCClosesTheFileCleanly) {
  if (!hilt::testing::program_on_path("socat")) GTEST_SKIP() << "socat is not installed";
  auto socat = socat_pair();
  const fs::path out = dir_ / "int.rins";
  auto hilt = capture({"--link", "serial:" + (dir_ / "host").string(), "--out", out.string()});
  ASSERT_TRUE(appears(dir_ / "int.json")) << hilt->err();
  const auto frames = nav_frames(0, 200);
  write_unit(dir_ / "unit", frames);
  ASSERT_TRUE(received(*hilt, frames.size())) << hilt->err();
  hilt->signal(SIGINT);
  ASSERT_EQ(hilt->wait(5s), 0) << hilt->err();
  EXPECT_TRUE(read_bytes(out) == frames);
  const auto j = read_json(dir_ / "int.json");
  EXPECT_EQ(j.at("complete"), true);
  EXPECT_EQ(j.at("end_reason"), "interrupted by SIGINT");
  EXPECT_EQ(j.at("sha256").get<std::string>(), sha256_file_hex(out));
}

TEST_F(CaptureCommand, VanishedPtyEndsWithExitCode2AndACompleteFile) {
  if (!hilt::testing::program_on_path("socat")) GTEST_SKIP() << "socat is not installed";
  auto socat = socat_pair();
  const fs::path out = dir_ / "gone.rins";
  auto hilt = capture({"--link", "serial:" + (dir_ / "host").string() + "?reconnect=0", "--out",
                       out.string(), "--duration", "20"});
  ASSERT_TRUE(appears(dir_ / "gone.json")) << hilt->err();
  const auto frames = nav_frames(0, 300);
  write_unit(dir_ / "unit", frames);
  ASSERT_TRUE(received(*hilt, frames.size())) << hilt->err();
  socat->signal(SIGTERM);  // the ptys disappear
  ASSERT_EQ(hilt->wait(5s), 2) << hilt->err();
  EXPECT_NE(hilt->err().find("hilt capture: error: lost "), std::string::npos) << hilt->err();
  EXPECT_NE(hilt->err().find("is complete up to that point (27000 bytes)"), std::string::npos)
      << hilt->err();
  EXPECT_TRUE(read_bytes(out) == frames);
  const auto j = read_json(dir_ / "gone.json");
  EXPECT_EQ(j.at("complete"), true);
  EXPECT_EQ(j.at("end_reason").get<std::string>().rfind("link lost: ", 0), 0u);
}

TEST_F(CaptureCommand, RecordsATcpPortAndEndsCleanlyWhenThePeerCloses) {
  testing::TcpServer server;
  const fs::path out = dir_ / "tcp.rins";
  const std::string spec = "tcp:127.0.0.1:" + std::to_string(server.port());
  auto hilt = capture({"--link", spec + "?reconnect=0", "--out", out.string(), "--duration", "20"});
  ASSERT_TRUE(server.accept(5000)) << hilt->err();
  const auto frames = nav_frames(7, 3000);
  server.send(frames);
  ASSERT_TRUE(received(*hilt, frames.size())) << hilt->err();
  server.drop();
  ASSERT_EQ(hilt->wait(5s), 2) << hilt->err();
  EXPECT_NE(hilt->err().find("hilt capture: error: lost " + spec + ": connection closed by peer; " +
                             out.string() + " is complete up to that point (270000 bytes)"),
            std::string::npos)
      << hilt->err();
  EXPECT_TRUE(read_bytes(out) == frames);
  const auto j = read_json(dir_ / "tcp.json");
  EXPECT_EQ(j.at("link").at("type"), "tcp");
  EXPECT_EQ(j.at("bytes"), 270000);
  EXPECT_EQ(j.at("stats").at("frames").at("nav"), 3000);
}

TEST_F(CaptureCommand, TcpCaptureForItsDuration) {
  testing::TcpServer server;
  const fs::path out = dir_ / "tcpd.rins";
  auto hilt = capture({"--link", "tcp:127.0.0.1:" + std::to_string(server.port()), "--out",
                       out.string(), "--duration", "1"});
  ASSERT_TRUE(server.accept(5000)) << hilt->err();
  const auto frames = nav_frames(0, 100);
  server.send(frames);
  ASSERT_EQ(hilt->wait(5s), 0) << hilt->err();
  EXPECT_TRUE(read_bytes(out) == frames);
  EXPECT_EQ(read_json(dir_ / "tcpd.json").at("end_reason"), "duration reached");
}

TEST_F(CaptureCommand, MissingDeviceAndBadSpecAreClearErrors) {
  const fs::path out = dir_ / "none.rins";
  if (!fs::exists("/dev/ttyUSB9")) {
    auto hilt = capture({"--link", "serial:/dev/ttyUSB9?baud=460800", "--out", out.string()});
    EXPECT_EQ(hilt->wait(5s), 2);
    EXPECT_EQ(hilt->err(),
              "hilt capture: error: cannot open /dev/ttyUSB9: No such file or directory\n");
    EXPECT_FALSE(fs::exists(out));  // nothing created for a link that never opened
  }
  auto bad = capture({"--link", "serial:/dev/ttyS0?baud=1", "--out", out.string()});
  EXPECT_EQ(bad->wait(5s), 2);
  EXPECT_NE(bad->err().find("bad link spec 'serial:/dev/ttyS0?baud=1': baud '1' is not one of"),
            std::string::npos)
      << bad->err();
  auto zero = capture({"--link", "tcp:127.0.0.1:9", "--out", out.string(), "--duration", "0"});
  EXPECT_EQ(zero->wait(5s), 2);
  EXPECT_EQ(zero->err(), "hilt capture: error: --duration must be > 0 s\n");
}

}  // namespace
}  // namespace hilt::rins_io
