#include "rins_io/command_client.hpp"

#include "rins_io/codec.hpp"

namespace hilt::rins {

void CommandClient::AckWatcher::on_frame(const RawFrame& frame) {
  if (frame.id == static_cast<std::uint8_t>(MessageId::kAck) && frame.payload.size() == 2 &&
      pending_id && frame.payload[0] == *pending_id && !result) {
    result = frame.payload[1];
  }
  next_.on_frame(frame);
}

CommandClient::CommandClient(Link& link, FrameHandler& frames, ByteSink* raw,
                             CommandOptions options)
    : options_(options), watcher_(frames), receiver_(link, watcher_, raw) {
  if (options_.attempts < 1) options_.attempts = 1;
  frame_.reserve(kMaxFrameBytes);
}

void CommandClient::send(const Command& command) {
  using Clock = std::chrono::steady_clock;
  const std::uint8_t id = message_id(command);
  const std::string name(message_name(id));
  frame_.clear();
  encode(command, frame_);
  watcher_.pending_id = id;
  watcher_.result.reset();
  struct ClearPending {  // no command is pending once send() returns or throws
    AckWatcher& w;
    ~ClearPending() { w.pending_id.reset(); }
  } clear{watcher_};

  for (int attempt = 1; attempt <= options_.attempts; ++attempt) {
    receiver_.link().write(frame_);
    const auto deadline = Clock::now() + options_.ack_timeout;
    while (!watcher_.result) {
      const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now());
      if (left <= std::chrono::milliseconds::zero()) break;
      receiver_.poll(left);
    }
    if (!watcher_.result) continue;
    const auto result = static_cast<AckResult>(*watcher_.result);
    if (result == AckResult::kOk) return;
    std::string message = name + " refused by unit: ";
    const std::string_view reason = ack_result_text(result);
    message += reason == "unknown result code"
                   ? "unknown result code " + std::to_string(*watcher_.result)
                   : std::string(reason);
    if (attempt > 1) {
      message += " (answer to attempt " + std::to_string(attempt) + " of " +
                 std::to_string(options_.attempts) +
                 "; an earlier attempt may have been accepted with its ACK lost)";
    }
    throw CommandError(message, id, result);
  }
  throw CommandError(name + ": no ACK from unit on " + receiver_.link().description() + " after " +
                         std::to_string(options_.attempts) + " attempts of " +
                         std::to_string(options_.ack_timeout.count()) + " ms",
                     id, std::nullopt);
}

}  // namespace hilt::rins
