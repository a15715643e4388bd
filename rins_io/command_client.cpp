#include "rins_io/command_client.hpp"

#include "rins_io/codec.hpp"

namespace hilt::rins_io {

CommandClient::CommandClient(Link& link, FrameHandler& frames, ByteSink* raw,
                             CommandOptions options)
    : options_(options),
      link_(link),
      pump_(link, frames, raw),
      serial_([&link](std::span<const std::uint8_t> frame) { link.write(frame); }),
      commands_(link.command_channel() != nullptr ? *link.command_channel() : serial_) {
  if (options_.attempts < 1) options_.attempts = 1;
  pump_.add_frames(serial_);
}

void CommandClient::send(const Command& command) {
  using Clock = std::chrono::steady_clock;
  const std::uint8_t id = message_id(command);
  const std::string name(message_name(id));
  for (int attempt = 1; attempt <= options_.attempts; ++attempt) {
    commands_.send(command);
    const auto deadline = Clock::now() + options_.ack_timeout;
    std::optional<AckResult> reply = commands_.reply();
    while (!reply) {
      const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now());
      if (left <= std::chrono::milliseconds::zero()) break;
      pump_.poll(left);
      reply = commands_.reply();
    }
    if (!reply) continue;
    const AckResult result = *reply;
    if (result == AckResult::kOk) return;
    std::string message = name + " refused by unit: ";
    const std::string_view reason = ack_result_text(result);
    message += reason == "unknown result code"
                   ? "unknown result code " + std::to_string(static_cast<int>(result))
                   : std::string(reason);
    if (attempt > 1) {
      message += " (answer to attempt " + std::to_string(attempt) + " of " +
                 std::to_string(options_.attempts) +
                 "; an earlier attempt may have been accepted with its ACK lost)";
    }
    throw CommandError(message, id, result);
  }
  throw CommandError(name + ": no ACK from unit on " + link_.description() + " after " +
                         std::to_string(options_.attempts) + " attempts of " +
                         std::to_string(options_.ack_timeout.count()) + " ms",
                     id, std::nullopt);
}

}  // namespace hilt::rins_io
