// The simulated unit's stream server over a real loopback TCP socket and a real pseudo-terminal:
// bytes both ways exactly, one host at a time, the bounded queue drops and counts what does not
// fit.
#include "sim/unit_stream_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <numeric>
#include <vector>

#include "tests/support/eventually.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt::sim {
namespace {

using namespace std::chrono_literals;
using hilt::testing::eventually;
constexpr auto kDeadline = 5s;

std::vector<std::uint8_t> counting_bytes(std::size_t n) {
  std::vector<std::uint8_t> v(n);
  std::iota(v.begin(), v.end(), std::uint8_t{0});
  return v;
}

UnitStreamOptions tcp(double time_scale = 1.0) {
  UnitStreamOptions o;
  o.transport = UnitStreamOptions::Transport::kTcp;
  o.time_scale = time_scale;
  return o;
}

int tcp_port(const UnitStreamServer& server) {
  const std::string& d = server.description();
  return std::stoi(d.substr(d.rfind(':') + 1));
}

int connect_to(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  return fd;
}

// Services the server until `want` bytes have arrived on `fd` (or the deadline); returns them.
std::vector<std::uint8_t> read_served(UnitStreamServer& server, int fd, std::size_t want,
                                      rins_io::ByteSink& from_host) {
  std::vector<std::uint8_t> got;
  bool closed = false;
  (void)eventually(
      [&] {
        server.service(from_host);
        pollfd p{fd, POLLIN, 0};
        if (::poll(&p, 1, 10) > 0) {
          std::uint8_t buf[4096];
          const ssize_t n = ::read(fd, buf, sizeof buf);
          if (n <= 0)
            closed = true;
          else
            got.insert(got.end(), buf, buf + n);
        }
        return closed || got.size() >= want;
      },
      kDeadline, 0ms);
  return got;
}

// Services the server until `sink` holds `want` bytes (or the deadline).
void service_until(UnitStreamServer& server, rins_io::VectorSink& sink, std::size_t want) {
  (void)eventually(
      [&] {
        if (sink.bytes().size() >= want) return true;
        server.wait_for_io(10ms);
        server.service(sink);
        return sink.bytes().size() >= want;
      },
      kDeadline, 0ms);
}

TEST(UnitStreamServer, TcpCarriesBytesBothWaysAndDropsWhatNoHostReads) {
  UnitStreamServer server(tcp());
  ASSERT_EQ(server.description().rfind("tcp:127.0.0.1:", 0), 0u) << server.description();
  rins_io::VectorSink from_host;
  const std::vector<std::uint8_t> early = counting_bytes(1000);
  server.send(early);
  server.service(from_host);  // nobody connected: the bytes go nowhere, counted
  EXPECT_EQ(server.dropped_bytes(), 1000u);
  EXPECT_EQ(server.queued_bytes(), 0u);

  const int host = connect_to(tcp_port(server));
  const std::vector<std::uint8_t> bytes = counting_bytes(200000);  // more than a socket buffer
  std::size_t offered = 0;
  std::vector<std::uint8_t> got;
  while (offered < bytes.size()) {  // offered in chunks that fit under the queue's bound
    const std::size_t n = std::min<std::size_t>(50000, bytes.size() - offered);
    server.send(std::span(bytes).subspan(offered, n));
    offered += n;
    const std::vector<std::uint8_t> chunk = read_served(server, host, n, from_host);
    got.insert(got.end(), chunk.begin(), chunk.end());
  }
  EXPECT_TRUE(got == bytes);
  EXPECT_EQ(server.dropped_bytes(), 1000u);

  const std::vector<std::uint8_t> command{0xAA, 0x55, 0x12, 0x00};
  ASSERT_EQ(::write(host, command.data(), command.size()), 4);
  service_until(server, from_host, command.size());
  EXPECT_TRUE(from_host.bytes() == command);
  ::close(host);
}

// One host at a time, as a device server in TCP-server mode with one connection: a second host is
// accepted and closed at once, and the first keeps its stream.
TEST(UnitStreamServer, ASecondHostIsRefusedAndTheFirstKeepsItsStream) {
  UnitStreamServer server(tcp());
  rins_io::NullSink ignored;
  const int first = connect_to(tcp_port(server));
  server.send(counting_bytes(10));
  ASSERT_EQ(read_served(server, first, 10, ignored).size(), 10u);
  const int second = connect_to(tcp_port(server));
  const std::vector<std::uint8_t> bytes = counting_bytes(20);
  server.send(bytes);
  EXPECT_TRUE(read_served(server, first, 20, ignored) == bytes);
  EXPECT_TRUE(read_served(server, second, 1, ignored).empty());  // closed: no byte, end of file
  std::uint8_t c;
  EXPECT_EQ(::read(second, &c, 1), 0);
  ::close(first);
  ::close(second);
}

TEST(UnitStreamServer, TheQueueHoldsAboutThreeAndAHalfSecondsOfWallTimeAtAnyScale) {
  for (const double scale : {1.0, 50.0, 1000.0}) {
    UnitStreamServer server(tcp(scale));
    const auto bound = static_cast<std::size_t>(UnitStreamServer::kMaxQueuedBytes *
                                                std::min(scale, UnitStreamServer::kMaxQueueScale));
    server.send(counting_bytes(bound + 1234));
    EXPECT_EQ(server.queued_bytes(), bound) << scale;
    EXPECT_EQ(server.dropped_bytes(), 1234u) << scale;
  }
}

TEST(UnitStreamServer, PtyCarriesBytesBothWaysBehindItsSymlink) {
  const hilt::testing::TempDir tmp("hilt-unit-pty");
  const std::filesystem::path link = tmp.file("unit");
  {
    UnitStreamOptions pty;
    pty.pty_symlink = link.string();
    UnitStreamServer server(pty);
    ASSERT_EQ(server.description().rfind("/dev/pts/", 0), 0u) << server.description();
    ASSERT_EQ(std::filesystem::read_symlink(link), server.description());
    const int host = ::open(link.c_str(), O_RDWR | O_NOCTTY);
    ASSERT_GE(host, 0);
    rins_io::VectorSink from_host;
    const std::vector<std::uint8_t> bytes = counting_bytes(3000);
    server.send(bytes);
    EXPECT_TRUE(read_served(server, host, bytes.size(), from_host) == bytes);
    const std::vector<std::uint8_t> command{0xAA, 0x55, 0x13, 0x00, 0x0D, 0x0A};
    ASSERT_EQ(::write(host, command.data(), command.size()), 6);
    service_until(server, from_host, command.size());
    EXPECT_TRUE(from_host.bytes() == command);  // raw mode: CR/LF untouched
    ::close(host);
  }
  EXPECT_FALSE(std::filesystem::exists(std::filesystem::symlink_status(link)));
}

}  // namespace
}  // namespace hilt::sim
