// `hilt sim --modbus-port`: the simulated unit stands on the served table. ModbusTurntable moves
// the table over real loopback TCP and the unit's own NAV frames (read from its TCP link) report
// the attitude the table was commanded to.
#include <arpa/inet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "core/angles.hpp"
#include "rins_io/codec.hpp"
#include "rins_io/nav_sample.hpp"
#include "rins_io/stream_parser.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/foreign_master_watch.hpp"
#include "turntable/attitude.hpp"
#include "turntable/in_position.hpp"
#include "turntable/limits.hpp"
#include "turntable/modbus_turntable.hpp"

namespace hilt::cli {
namespace {

using namespace std::chrono_literals;
constexpr double kZeroAzimuthDeg = 20.0;
constexpr double kHeadingTolDeg = 0.05;  // the unit's navigation error over a few rig minutes

// hilt sim as a child process.
class SimProcess : public hilt::testing::ChildProcess {
 public:
  explicit SimProcess(std::vector<std::string> args) : ChildProcess(sim_args(std::move(args))) {}
  // The next stdout line (empty on timeout or end).
  std::string line() { return read_line(10s).value_or(""); }
  int terminate() {
    signal(SIGTERM);
    return wait(30s).value_or(-1);
  }

 private:
  static std::vector<std::string> sim_args(std::vector<std::string> args) {
    args.insert(args.begin(), {HILT_EXE, "sim"});
    return args;
  }
};

int port_of(const std::string& line) { return std::stoi(line.substr(line.rfind(':') + 1)); }

// The last NAV sample of about `seconds` of the unit's TCP stream.
class NavReader : public rins_io::FrameHandler {
 public:
  explicit NavReader(int port) : fd_(socket(AF_INET, SOCK_STREAM, 0)) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    EXPECT_EQ(connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  }
  ~NavReader() override { close(fd_); }
  std::optional<rins_io::NavSample> last_after(double seconds) {
    last_.reset();
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    std::uint8_t buf[4096];
    while (std::chrono::steady_clock::now() < end) {
      pollfd p{fd_, POLLIN, 0};
      if (poll(&p, 1, 50) <= 0) continue;
      const ssize_t n = read(fd_, buf, sizeof buf);
      if (n <= 0) break;
      parser_.feed({buf, static_cast<std::size_t>(n)});
    }
    return last_;
  }
  void on_frame(const rins_io::RawFrame& f) override {
    if (f.id != static_cast<std::uint8_t>(rins_io::MessageId::kNav) || f.payload.size() != 84)
      return;
    const rins_io::NavFrame frame =
        rins_io::decode_nav(std::span<const std::uint8_t, 84>(f.payload.data(), 84));
    last_ = rins_io::to_sample(frame, unwrap_.unwrap(frame.counter));
  }

 private:
  int fd_;
  rins_io::StreamParser parser_{*this};
  rins_io::CounterUnwrapper unwrap_;
  std::optional<rins_io::NavSample> last_;
};

TEST(CmdSimModbus, TheUnitReportsTheAttitudeTheServedTableWasCommandedTo) {
  SimProcess sim({"--rins-tcp", "0", "--modbus-port", "0", "--time-scale", "10",
                  "--table-zero-azimuth", std::to_string(kZeroAzimuthDeg)});
  const std::string unit_line = sim.line();
  const std::string modbus_line = sim.line();
  ASSERT_THAT(unit_line, ::testing::StartsWith("tcp:127.0.0.1:"));
  ASSERT_THAT(modbus_line, ::testing::StartsWith("modbus:127.0.0.1:"));
  NavReader nav(port_of(unit_line));

  turntable::ModbusOptions o;
  o.endpoint.host = "127.0.0.1";
  o.endpoint.port = port_of(modbus_line);
  o.limits.axes = {turntable::AxisLimits{60, 100}, turntable::AxisLimits{60, 100},
                   turntable::AxisLimits{60, 100}};
  o.foreign_master_watch_s = hilt::testing::kQuickWatchS;  // nobody else drives this table
  turntable::ModbusTurntable table(o);
  table.connect();
  EXPECT_EQ(table.identify().axis_count, 3);
  table.enable();
  SteadyClock clock;
  turntable::MoveProfile p;
  p.max_rate_dps = {60, 60, 60};
  p.accel_dps2 = {100, 100, 100};
  for (const double heading : {0.0, 90.0, 250.0}) {
    const auto targets = turntable::set_attitude(table, {heading, 0, 0}, kZeroAzimuthDeg, p);
    ASSERT_TRUE(turntable::wait_in_position(table, clock, targets, 10.0));
    const auto s = nav.last_after(0.3);
    ASSERT_TRUE(s.has_value());
    EXPECT_NEAR(wrap_180(s->heading_deg - heading), 0, kHeadingTolDeg) << heading;
    EXPECT_NEAR(s->pitch_deg, 0, kHeadingTolDeg);
  }
  const auto targets = turntable::set_attitude(table, {0, 30, 0}, kZeroAzimuthDeg, p);
  ASSERT_TRUE(turntable::wait_in_position(table, clock, targets, 10.0));
  const auto s = nav.last_after(0.3);
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(s->pitch_deg, 30, kHeadingTolDeg);
  table.disable();
  EXPECT_EQ(sim.terminate(), 0);
}

}  // namespace
}  // namespace hilt::cli
