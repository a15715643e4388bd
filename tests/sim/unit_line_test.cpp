// One host at a time on hilt sim's unit lines, as a device server with one connection: a second
// host is refused (accepted and closed) while the first keeps its stream, and hilt, as that second
// host, says the unit's line is in use by another host.
#include <arpa/inet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "rins_io/link_spec.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt::sim {
namespace {

using ::testing::HasSubstr;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

int connect_loopback(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// Bytes read from `fd` within `timeout`; -1 when the peer closed the connection first.
long read_for(int fd, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  long total = 0;
  std::uint8_t buf[8192];
  while (Clock::now() < deadline) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 20) <= 0) continue;
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n <= 0) return -1;
    total += n;
  }
  return total;
}

int port_of(const std::string& spec) { return std::stoi(spec.substr(spec.rfind(':') + 1)); }

class UnitLine : public ::testing::Test {
 protected:
  void start_sim(std::vector<std::string> args) {
    args.insert(args.begin(), {HILT_EXE, "sim", "--time-scale", "50"});
    sim_ = std::make_unique<testing::ChildProcess>(args);
  }
  std::string line() { return sim_->read_line(10s).value_or(""); }
  // `hilt capture` on `link` for 2 s, as a second host.
  std::unique_ptr<testing::ChildProcess> capture(const std::string& link) {
    return std::make_unique<testing::ChildProcess>(
        std::vector<std::string>{HILT_EXE, "capture", "--link", link, "--out",
                                 (tmp_.path() / "second.rins").string(), "--duration", "2"},
        testing::ChildOptions{.env = {"HILT_LOCK_DIR=" + (tmp_.path() / "locks").string()}});
  }
  void TearDown() override {
    if (!sim_) return;
    sim_->signal(SIGTERM);
    sim_->wait(10s);
  }
  testing::TempDir tmp_{"hilt-unit-line"};
  std::unique_ptr<testing::ChildProcess> sim_;
};

TEST_F(UnitLine, ASecondHostOnTheStreamIsRefusedAndTheFirstKeepsItsStream) {
  start_sim({"--rins-tcp", "0", "--ideal"});
  const std::string spec = line();
  ASSERT_THAT(spec, HasSubstr("tcp:127.0.0.1:"));
  const int first = connect_loopback(port_of(spec));
  ASSERT_GE(first, 0);
  ASSERT_GT(read_for(first, 300ms), 1000);  // NAV frames flow to the first host

  const int second = connect_loopback(port_of(spec));
  ASSERT_GE(second, 0);                 // accepted by the kernel ...
  EXPECT_EQ(read_for(second, 2s), -1);  // ... and closed by the server, no byte sent
  ::close(second);
  auto hilt = capture(spec + "?reconnect=1");
  ASSERT_EQ(hilt->wait(20s), 2) << hilt->err();
  EXPECT_THAT(hilt->err(), HasSubstr("the unit's line " + spec + " is in use by another host"));

  // 0.5 s of wall at 50x is 25 s of 200 Hz NAV (88-byte frames): the stream never stopped.
  EXPECT_GT(read_for(first, 500ms), 100000);
  ::close(first);
}

TEST_F(UnitLine, ASecondModbusHostIsRefusedAndTheFirstKeepsPolling) {
  start_sim({"--rins-tcp", "0", "--unit-modbus-port", "0"});
  line();  // the serial stream
  const std::string spec = line();
  ASSERT_THAT(spec, HasSubstr("modbus-tcp:127.0.0.1:"));
  const std::unique_ptr<rins_io::Link> first = rins_io::open_link(rins_io::parse_link_spec(spec));
  std::vector<std::uint8_t> buf(4096);
  const auto drain = [&](std::chrono::milliseconds span) {
    long total = 0;
    const auto until = Clock::now() + span;
    while (Clock::now() < until) total += static_cast<long>(first->read_some(buf, 50ms).size);
    return total;
  };
  ASSERT_GT(drain(500ms), 1000);

  auto hilt = capture(spec);
  ASSERT_EQ(hilt->wait(30s), 2) << hilt->err();
  EXPECT_THAT(hilt->err(), HasSubstr("the unit's line modbus-tcp:127.0.0.1:"));
  EXPECT_THAT(hilt->err(), HasSubstr("is in use by another host"));
  EXPECT_GT(drain(500ms), 10000);  // the first host's records kept coming
}

}  // namespace
}  // namespace hilt::sim
