// The serial implementation of the typed command interface: a command is its RINS-SER-1 frame on
// the line, its reply the ACK frame of that id in the unit's stream. (The Modbus command block:
// modbus_unit_link_test.cpp; waiting and retries: command_client_test.cpp.)
#include "rins_io/unit_commands.hpp"

#include <gtest/gtest.h>

#include "rins_io/codec.hpp"
#include "rins_io/link_pump.hpp"

namespace hilt::rins_io {
namespace {

TEST(SerialCommands, ACommandIsItsFrameAndItsReplyTheAckOfItsIdInTheStream) {
  std::vector<std::vector<std::uint8_t>> line;
  SerialCommands commands(
      [&](std::span<const std::uint8_t> f) { line.emplace_back(f.begin(), f.end()); });
  LinkPump stream;
  stream.add_frames(commands);

  commands.send(SetScheme{6.0f, 2, 30.0f, 180.0f});
  ASSERT_EQ(line.size(), 1u);
  std::vector<std::uint8_t> expected;
  encode(SetScheme{6.0f, 2, 30.0f, 180.0f}, expected);
  EXPECT_EQ(line[0], expected);
  EXPECT_FALSE(commands.reply());

  std::vector<std::uint8_t> bytes;
  encode(NavFrame{.counter = 1}, bytes);
  encode(Ack{message_id(Command{Stop{}}), AckResult::kOk}, bytes);  // another command's: ignored
  stream.deliver(bytes);
  EXPECT_FALSE(commands.reply());
  bytes.clear();
  encode(Ack{message_id(Command{SetScheme{}}), AckResult::kOutOfRange}, bytes);
  encode(Ack{message_id(Command{SetScheme{}}), AckResult::kOk},
         bytes);  // a late second: the first counts
  stream.deliver(bytes);
  ASSERT_TRUE(commands.reply());
  EXPECT_EQ(*commands.reply(), AckResult::kOutOfRange);

  commands.send(Stop{});  // a new command: the old reply no longer counts
  EXPECT_FALSE(commands.reply());
  bytes.clear();
  encode(Ack{message_id(Command{Stop{}}), AckResult::kOk}, bytes);
  stream.deliver(bytes);
  ASSERT_TRUE(commands.reply());
  EXPECT_EQ(*commands.reply(), AckResult::kOk);
  EXPECT_EQ(line.size(), 2u);
}

}  // namespace
}  // namespace hilt::rins_io
