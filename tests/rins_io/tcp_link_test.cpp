// TcpLink against a real loopback TCP server (a serial device server in raw mode).
#include "rins_io/tcp_link.hpp"

#include <gtest/gtest.h>

#include <thread>

#include "read_all.hpp"
#include "rins_io/codec.hpp"
#include "tcp_server.hpp"

namespace hilt::rins_io {
namespace {

using namespace std::chrono_literals;
using testing::read_all;
using testing::TcpServer;

TcpSettings settings_for(const TcpServer& server, double reconnect_s) {
  TcpSettings t;
  t.host = "127.0.0.1";
  t.port = server.port();
  t.reconnect_s = reconnect_s;
  t.connect_timeout_s = 1.0;
  return t;
}

std::vector<std::uint8_t> nav_frames(std::uint32_t first, int count) {
  std::vector<std::uint8_t> out;
  for (int i = 0; i < count; ++i)
    encode(NavFrame{.counter = first + static_cast<std::uint32_t>(i)}, out);
  return out;
}

TEST(TcpLink, BytesArriveCompleteAndByteIdentical) {
  TcpServer server;
  TcpLink link(settings_for(server, 0));
  ASSERT_TRUE(server.accept());
  const auto frames = nav_frames(0, 3000);
  std::thread sender([&] { server.send(frames); });
  const auto got = read_all(link, frames.size(), 10s);
  sender.join();
  EXPECT_EQ(got.size(), frames.size());
  EXPECT_TRUE(got == frames);
  EXPECT_EQ(link.description(),
            "tcp:127.0.0.1:" + std::to_string(server.port()) + "?reconnect=0&connect_timeout=1");
}

TEST(TcpLink, WriteReachesTheServer) {
  TcpServer server;
  TcpLink link(settings_for(server, 0));
  ASSERT_TRUE(server.accept());
  const auto frame = encode_frame(Stop{});
  link.write(frame);
  std::uint8_t buf[16] = {};
  std::size_t got = 0;
  while (got < frame.size()) {
    const auto n = ::recv(server.client(), buf + got, sizeof buf - got, 0);
    ASSERT_GT(n, 0);
    got += static_cast<std::size_t>(n);
  }
  EXPECT_TRUE(std::equal(frame.begin(), frame.end(), buf));
}

TEST(TcpLink, RefusedConnectionNamesTheAddress) {
  std::uint16_t port;
  {
    TcpServer server;
    port = server.port();
  }  // closed: nothing listens there now
  TcpSettings t;
  t.host = "127.0.0.1";
  t.port = port;
  try {
    TcpLink link(t);
    FAIL();
  } catch (const LinkError& e) {
    EXPECT_EQ(std::string(e.what()),
              "cannot connect to tcp:127.0.0.1:" + std::to_string(port) + ": Connection refused");
  }
}

TEST(TcpLink, PeerClosingWithoutReconnectIsAClearError) {
  TcpServer server;
  TcpLink link(settings_for(server, 0));
  ASSERT_TRUE(server.accept());
  const auto frames = nav_frames(0, 10);
  server.send(frames);
  EXPECT_TRUE(read_all(link, frames.size(), 5s) == frames);
  server.drop();
  std::array<std::uint8_t, 64> buf{};
  try {
    for (int i = 0; i < 20; ++i) link.read_some(buf, 100ms);
    FAIL();
  } catch (const LinkError& e) {
    EXPECT_EQ(std::string(e.what()), "lost tcp:127.0.0.1:" + std::to_string(server.port()) +
                                         ": connection closed by peer");
  }
}

TEST(TcpLink, ReconnectsAfterThePeerDropsAndKeepsReading) {
  TcpServer server;
  TcpLink link(settings_for(server, 5));
  ASSERT_TRUE(server.accept());
  const auto first = nav_frames(0, 10);
  const auto second = nav_frames(10, 10);
  server.send(first);
  EXPECT_TRUE(read_all(link, first.size(), 5s) == first);
  server.drop();
  std::thread peer([&] {
    if (server.accept()) server.send(second);
  });
  const auto got = read_all(link, second.size(), 5s);
  peer.join();
  EXPECT_TRUE(got == second);
  EXPECT_EQ(link.reconnects(), 1);
  EXPECT_TRUE(link.connected());
}

TEST(TcpLink, GivesUpAfterTheReconnectWindowWithoutHanging) {
  auto server = std::make_unique<TcpServer>();
  TcpSettings t = settings_for(*server, 0.5);
  TcpLink link(t);
  ASSERT_TRUE(server->accept());
  server.reset();  // the device server goes away entirely
  std::array<std::uint8_t, 64> buf{};
  const auto start = std::chrono::steady_clock::now();
  std::string what;
  try {
    for (int i = 0; i < 100; ++i) {
      const auto before = std::chrono::steady_clock::now();
      link.read_some(buf, 100ms);
      EXPECT_LT(std::chrono::steady_clock::now() - before, 600ms);  // each call stays bounded
    }
  } catch (const LinkError& e) {
    what = e.what();
  }
  const auto waited = std::chrono::steady_clock::now() - start;
  EXPECT_EQ(what, "lost tcp:127.0.0.1:" + std::to_string(t.port) +
                      ": connection closed by peer; reconnecting for 0.5 s failed: Connection "
                      "refused");
  EXPECT_GE(waited, 450ms);
  EXPECT_LT(waited, 3s);
}

}  // namespace
}  // namespace hilt::rins_io
