// `hilt sim` as separate hardware: the real executable, over a real pseudo-terminal and a real
// loopback TCP socket, paced by --time-scale; its options and its errors.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "rins_io/capture_reader.hpp"
#include "rins_io/codec.hpp"
#include "sim_test_util.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/eventually.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt::sim {
namespace {

using namespace std::chrono_literals;
using hilt::testing::eventually;
constexpr auto kStartTimeout = std::chrono::seconds(10);

// `hilt ARGS` as a child process.
class Process : public hilt::testing::ChildProcess {
 public:
  explicit Process(std::vector<std::string> args) : ChildProcess(HILT_EXE, std::move(args)) {}
  // First line of stdout (the device path or tcp:HOST:PORT); "" if none came.
  std::string read_line() { return ChildProcess::read_line(kStartTimeout).value_or(""); }
  std::string read_stderr() const { return err(); }
  // Exit code, or -1 when it did not exit within the timeout.
  int wait(std::chrono::milliseconds timeout) { return ChildProcess::wait(timeout).value_or(-1); }
};

// Reads from fd into the parser until `done` holds, the stream ends or the timeout passes.
void pump(int fd, test::ParsingSink& sink, const std::function<bool()>& done,
          std::chrono::milliseconds timeout = 10s) {
  std::uint8_t buf[8192];
  bool ended = false;
  (void)eventually(
      [&] {
        if (done()) return true;
        pollfd p{fd, POLLIN, 0};
        if (::poll(&p, 1, 20) > 0) {
          const ssize_t n = ::read(fd, buf, sizeof buf);
          if (n <= 0)
            ended = true;
          else
            sink.on_bytes(std::span<const std::uint8_t>(buf, static_cast<std::size_t>(n)));
        }
        return ended || done();
      },
      timeout, 0ms);
}

void send(int fd, const rins_io::Command& command) {
  std::vector<std::uint8_t> bytes;
  rins_io::encode(command, bytes);
  ASSERT_EQ(::write(fd, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
}

TEST(HiltSim, ServesTheUnitOnLoopbackTcpPacedByTheTimeScale) {
  Process sim({"sim", "--rins-tcp", "0", "--time-scale", "50", "--duration", "30", "--ideal"});
  const std::string where = sim.read_line();
  ASSERT_EQ(where.rfind("tcp:127.0.0.1:", 0), 0u) << where;
  const int port = std::stoi(where.substr(14));
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  send(fd, rins_io::SetScheme{60.0f, 1, 60.0f, 90.0f});
  send(fd, rins_io::StartScheme{});
  send(fd, rins_io::SetScheme{0.01f, 1, 60.0f, 90.0f});  // out of range
  test::ParsingSink sink;
  pump(fd, sink, [] { return false; });  // to the end: 30 s of rig time take 0.6 s of wall
  ::close(fd);
  EXPECT_EQ(sim.wait(std::chrono::seconds(5)), 0) << sim.read_stderr();
  const auto& f = sink.frames;
  ASSERT_GE(f.acks.size(), 3u);
  EXPECT_EQ(f.acks[0].result, rins_io::AckResult::kOk);
  EXPECT_EQ(f.acks[1].result, rins_io::AckResult::kOk);
  EXPECT_EQ(f.acks[2].result, rins_io::AckResult::kBusy);  // the scheme runs: busy comes first
  ASSERT_GT(f.nav.size(), 1000u);
  EXPECT_EQ(sink.stats().crc_errors, 0u);
  EXPECT_EQ(sink.stats().counter_gaps, 0u);
  bool saw_step_1 = false;
  for (const auto& n : f.nav) saw_step_1 |= n.scheme_step() == 1;
  EXPECT_TRUE(saw_step_1);
}

TEST(HiltSim, ServesTheUnitOnAPseudoTerminalAndStopsCleanlyOnSigterm) {
  Process sim({"sim", "--time-scale", "20", "--seed", "3"});
  const std::string device = sim.read_line();
  ASSERT_EQ(device.rfind("/dev/pts/", 0), 0u) << device;
  const int fd = ::open(device.c_str(), O_RDWR | O_NOCTTY);
  ASSERT_GE(fd, 0) << device;
  termios tio{};
  ASSERT_EQ(::tcgetattr(fd, &tio), 0);
  ::cfmakeraw(&tio);
  ::tcsetattr(fd, TCSANOW, &tio);
  send(fd, rins_io::SetCompensation{0.02, 0.0});  // out of range
  send(fd, rins_io::NavReset{30.0, 100.0, 0.0f});
  test::ParsingSink sink;
  // Both answers, more than 1000 NAV frames (5 s of rig time, 0.25 s of wall) and the reset seen.
  pump(fd, sink, [&] {
    const auto& f = sink.frames;
    return f.acks.size() >= 2 && f.nav.size() > 1000 && std::abs(f.nav.back().lat_deg - 30) < 1e-3;
  });
  sim.signal(SIGTERM);
  EXPECT_EQ(sim.wait(std::chrono::seconds(3)), 0);
  ::close(fd);
  const auto& f = sink.frames;
  ASSERT_EQ(f.acks.size(), 2u);
  EXPECT_EQ(f.acks[0].command_id, 0x13);
  EXPECT_EQ(f.acks[0].result, rins_io::AckResult::kOutOfRange);
  EXPECT_EQ(f.acks[1].result, rins_io::AckResult::kOk);
  ASSERT_GT(f.nav.size(), 1000u);
  EXPECT_NEAR(f.nav.back().lat_deg, 30.0, 1e-3);  // NAV_RESET took effect
  EXPECT_EQ(sink.stats().crc_errors, 0u);
  EXPECT_NE(sim.read_stderr().find("stopped by signal"), std::string::npos);
}

TEST(HiltSim, WritesACaptureWithTheStairs) {
  const hilt::testing::TempDir dir("hilt-cmd-sim");
  const std::filesystem::path path = dir.file("capture.rins");
  Process sim({"sim", "--capture", path.string(), "--rates", "60", "--cycles", "1", "--ideal",
               "--encoder-delay", "3.5e-4", "--accel-delay", "5.2e-4", "--imu-frames"});
  EXPECT_EQ(sim.wait(std::chrono::seconds(20)), 0) << sim.read_stderr();
  const rins_io::NavCapture capture = rins_io::read_nav_capture(path);
  const double expected_frames = (10 + 2 * 14.4 + 2 * 6.3 + 10) / World::kCycleS;
  EXPECT_NEAR(static_cast<double>(capture.samples.size()), expected_frames, 2.0);
  EXPECT_GT(capture.stats.other, capture.samples.size());  // IMU frames and the ACKs
  // Heading in the backward pass below the forward pass by 2 w dt_ge = 0.042 deg.
  double fwd = 0, bwd = 0;
  int nf = 0, nb = 0;
  for (const rins_io::NavSample& s : capture.samples) {
    if (s.time_s > 12 && s.time_s < 16) fwd += wrap_180(s.heading_deg), ++nf;
    if (s.time_s > 19 && s.time_s < 23) bwd += wrap_180(s.heading_deg), ++nb;
  }
  EXPECT_NEAR(bwd / nb - fwd / nf, -0.042, 0.02 * 0.042);
}

TEST(HiltSim, BadOptionsGiveAClearErrorAndExitCode2) {
  const hilt::testing::TempDir dir("hilt-cmd-sim");
  const std::string never = dir.file("never.rins").string();
  {
    Process sim({"sim", "--encoder-delay", "0.5", "--capture", never});
    EXPECT_EQ(sim.wait(std::chrono::seconds(5)), 2);
    EXPECT_NE(sim.read_stderr().find("encoder_delay_s"), std::string::npos);
  }
  {
    Process sim({"sim", "--rates", "1,x", "--capture", never});
    EXPECT_EQ(sim.wait(std::chrono::seconds(5)), 2);
    EXPECT_NE(sim.read_stderr().find("--rates"), std::string::npos);
  }
  {
    Process sim({"sim", "--encoder-harmonic", "0.1,2,3", "--capture", never});
    EXPECT_EQ(sim.wait(std::chrono::seconds(5)), 2);
    EXPECT_NE(sim.read_stderr().find("--encoder-harmonic"), std::string::npos);
  }
  {
    Process sim({"sim", "--time-scale", "0"});
    EXPECT_EQ(sim.wait(std::chrono::seconds(5)), 2);
    EXPECT_NE(sim.read_stderr().find("--time-scale"), std::string::npos);
  }
  {
    Process sim({"sim", "--capture", "/nonexistent-dir/c.rins", "--rates", "60", "--cycles", "1"});
    EXPECT_EQ(sim.wait(std::chrono::seconds(10)), 2);
    EXPECT_NE(sim.read_stderr().find("/nonexistent-dir/c.rins"), std::string::npos);
  }
  EXPECT_FALSE(std::filesystem::exists(never));
}

}  // namespace
}  // namespace hilt::sim
