#pragma once
// Command client of ICD RINS-SER-1 on any Link: sends a command frame, waits for the unit's ACK
// with a timeout per attempt and a bounded number of attempts, and keeps delivering every frame
// that arrives meanwhile (NAV, IMU, the ACK itself) to the caller's handler and raw sink, so a
// capture running on the same link loses nothing while a command is in flight.
//
// The ICD's ACK carries only the command id, so an ACK is matched to the pending command by id;
// ACKs for other ids (late answers to an abandoned command) are delivered but otherwise ignored.
#include <chrono>
#include <optional>
#include <vector>

#include "rins_io/link_receiver.hpp"
#include "rins_io/messages.hpp"

namespace hilt::rins {

struct CommandOptions {
  std::chrono::milliseconds ack_timeout{250};  // per attempt (the unit answers within a cycle)
  int attempts = 3;                            // sends of the same frame before giving up
};

// A command that was refused (result() set) or never answered (result() empty).
class CommandError : public Error {
 public:
  CommandError(const std::string& message, std::uint8_t command_id, std::optional<AckResult> result)
      : Error(message), command_id_(command_id), result_(result) {}
  std::uint8_t command_id() const noexcept { return command_id_; }
  std::optional<AckResult> result() const noexcept { return result_; }

 private:
  std::uint8_t command_id_;
  std::optional<AckResult> result_;
};

class CommandClient {
 public:
  CommandClient(Link& link, FrameHandler& frames, ByteSink* raw = nullptr,
                CommandOptions options = {});
  CommandClient(const CommandClient&) = delete;
  CommandClient& operator=(const CommandClient&) = delete;

  // Sends `command` and returns once the unit ACKs it with result 0. Throws CommandError
  // ("SET_SCHEME refused by unit: value out of range", "STOP: no ACK from unit on ... after 3
  // attempts of 250 ms") or LinkError when the link is lost. A refusal is not retried.
  void send(const Command& command);
  // Receives for at most `timeout` with no command pending (the capture loop between commands).
  std::size_t poll(std::chrono::milliseconds timeout) { return receiver_.poll(timeout); }

  const LinkStats& stats() const noexcept { return receiver_.stats(); }
  LinkReceiver& receiver() noexcept { return receiver_; }
  const CommandOptions& options() const noexcept { return options_; }

 private:
  // Forwards every frame and notes the ACK of the pending command.
  struct AckWatcher : FrameHandler {
    explicit AckWatcher(FrameHandler& next) : next_(next) {}
    void on_frame(const RawFrame& frame) override;
    FrameHandler& next_;
    std::optional<std::uint8_t> pending_id;
    std::optional<std::uint8_t> result;
  };

  CommandOptions options_;
  AckWatcher watcher_;
  LinkReceiver receiver_;
  std::vector<std::uint8_t> frame_;
};

}  // namespace hilt::rins
