#include "rins_io/unit_commands.hpp"

#include "rins_io/codec.hpp"

namespace hilt::rins_io {

void SerialCommands::send(const Command& command) {
  frame_.clear();
  encode(command, frame_);
  pending_ = message_id(command);
  reply_.reset();
  write_(frame_);
}

void SerialCommands::on_frame(const RawFrame& frame) {
  if (frame.id == static_cast<std::uint8_t>(MessageId::kAck) && frame.payload.size() == 2 &&
      pending_ && frame.payload[0] == *pending_ && !reply_)
    reply_ = static_cast<AckResult>(frame.payload[1]);
}

}  // namespace hilt::rins_io
