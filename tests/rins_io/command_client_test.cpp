// CommandClient against a tiny fake unit on a real pty: it streams NAV frames and answers each
// command with a scripted ACK result, or not at all.
#include "rins_io/command_client.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <thread>

#include "pty_pair.hpp"
#include "rins_io/byte_order.hpp"
#include "rins_io/codec.hpp"
#include "rins_io/serial_link.hpp"

namespace hilt::rins_io {
namespace {

using namespace std::chrono_literals;
using testing::PtyPair;

// The fake unit: on the pty master, parses the host's frames; for each command sends 3 NAV frames
// and then (unless silent) an ACK with `result`.
class FakeUnit : FrameHandler {
 public:
  explicit FakeUnit(PtyPair& pty) : pty_(pty), parser_(*this), thread_([this] { loop(); }) {}
  ~FakeUnit() override {
    stop_ = true;
    thread_.join();
  }
  std::atomic<int> result{0};  // -1: never answer
  std::atomic<int> commands_received{0};
  std::atomic<std::uint32_t> nav_sent{0};
  std::atomic<int> last_command_id{-1};

 private:
  void loop() {
    while (!stop_) {
      pollfd p{pty_.master(), POLLIN, 0};
      if (::poll(&p, 1, 10) <= 0) continue;
      if (p.revents & POLLNVAL) return;
      std::uint8_t buf[512];
      const auto n = ::read(pty_.master(), buf, sizeof buf);
      if (n <= 0) {  // EIO until the slave is opened; EBADF once the test closed the master
        std::this_thread::sleep_for(5ms);
        continue;
      }
      parser_.feed(std::span(buf, static_cast<std::size_t>(n)));
    }
  }
  void on_frame(const RawFrame& frame) override {
    ++commands_received;
    last_command_id = frame.id;
    std::vector<std::uint8_t> out;
    for (int i = 0; i < 3; ++i) encode(NavFrame{.counter = nav_sent++}, out);
    if (result >= 0) encode(Ack{frame.id, static_cast<AckResult>(result.load())}, out);
    pty_.write(out);
  }

  PtyPair& pty_;
  StreamParser parser_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

struct NavCounter : FrameHandler {
  std::vector<std::uint32_t> nav;
  int acks = 0;
  void on_frame(const RawFrame& f) override {
    if (f.id == 0x01 && f.payload.size() == 84)
      nav.push_back(get_le<std::uint32_t>(f.payload.data()));
    if (f.id == 0x81) ++acks;
  }
};

struct Rig {
  PtyPair pty;
  FakeUnit unit{pty};
  SerialLink link{SerialSettings{.device = pty.slave_path()}};
  NavCounter frames;
  CommandClient client{link, frames, nullptr, CommandOptions{.ack_timeout = 150ms, .attempts = 3}};
};

TEST(CommandClient, AcceptedCommandReturnsAndNavFramesMeanwhileAreDelivered) {
  Rig rig;
  rig.client.send(SetScheme{12.0f, 2, 30.0f, 180.0f});
  rig.client.send(StartScheme{});
  EXPECT_EQ(rig.unit.commands_received, 2);
  EXPECT_EQ(rig.unit.last_command_id, 0x11);
  // The 3 NAV frames the unit sent before each ACK reached the handler, and so did the ACKs.
  EXPECT_EQ(rig.frames.nav, (std::vector<std::uint32_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(rig.frames.acks, 2);
  EXPECT_EQ(rig.client.stats().nav, 6u);
  EXPECT_EQ(rig.client.stats().other, 2u);
}

TEST(CommandClient, EveryRefusalBecomesAnErrorNamingCommandAndReason) {
  struct Case {
    AckResult result;
    Command command;
    const char* message;
  };
  const Case cases[] = {
      {AckResult::kBadLength, NavReset{40, 116, 50}, "NAV_RESET refused by unit: bad length"},
      {AckResult::kOutOfRange, SetScheme{99.0f, 4, 30.0f, 180.0f},
       "SET_SCHEME refused by unit: value out of range"},
      {AckResult::kBusy, StartScheme{}, "START_SCHEME refused by unit: busy (scheme running)"},
      {AckResult::kUnknownCommand, SetCompensation{1e-3, 2e-3},
       "SET_COMPENSATION refused by unit: unknown command"},
      {static_cast<AckResult>(7), Stop{}, "STOP refused by unit: unknown result code 7"},
  };
  Rig rig;
  for (const Case& c : cases) {
    rig.unit.result = static_cast<int>(c.result);
    const int before = rig.unit.commands_received;
    try {
      rig.client.send(c.command);
      ADD_FAILURE() << c.message << ": no error";
    } catch (const CommandError& e) {
      EXPECT_STREQ(e.what(), c.message);
      EXPECT_EQ(e.command_id(), message_id(c.command));
      ASSERT_TRUE(e.result().has_value());
      EXPECT_EQ(*e.result(), c.result);
    }
    EXPECT_EQ(rig.unit.commands_received - before, 1) << "a refusal is not retried";
  }
  EXPECT_EQ(rig.frames.nav.size(), 15u);
}

TEST(CommandClient, NoAckTimesOutAfterBoundedRetries) {
  Rig rig;
  rig.unit.result = -1;
  const auto start = std::chrono::steady_clock::now();
  try {
    rig.client.send(Stop{});
    FAIL() << "no error without an ACK";
  } catch (const CommandError& e) {
    EXPECT_EQ(std::string(e.what()), "STOP: no ACK from unit on " + rig.link.description() +
                                         " after 3 attempts of 150 ms");
    EXPECT_FALSE(e.result().has_value());
  }
  const auto waited = std::chrono::steady_clock::now() - start;
  EXPECT_GE(waited, 3 * 150ms);
  EXPECT_LT(waited, 3 * 150ms + 1s);
  EXPECT_EQ(rig.unit.commands_received, 3);  // sent three times
  EXPECT_EQ(rig.frames.nav.size(), 9u);      // the NAV frames still arrived
  // The client is usable afterwards: the unit answers again.
  rig.unit.result = 0;
  rig.client.send(Stop{});
  EXPECT_EQ(rig.unit.commands_received, 4);
}

TEST(CommandClient, LostLinkIsALinkErrorNotAHang) {
  Rig rig;
  rig.unit.result = -1;
  rig.pty.close_master();
  EXPECT_THROW(rig.client.send(Stop{}), LinkError);
}

}  // namespace
}  // namespace hilt::rins_io
