#pragma once
// Command client on any Link: sends a command through the unit's typed command channel (the serial
// encoding, or the link's own: the Modbus unit's command block), waits for the unit's reply with a
// timeout per attempt and a bounded number of attempts, and keeps delivering every frame that
// arrives meanwhile (NAV, IMU, an ACK) to the caller's handler and raw sink, so a capture running
// on the same link loses nothing while a command is in flight.
//
// The ICD's ACK carries only the command id, so on a serial link a reply is matched to the pending
// command by id; ACKs for other ids (late answers to an abandoned command) are delivered but
// otherwise ignored.
#include <chrono>
#include <optional>
#include <vector>

#include "rins_io/link_pump.hpp"
#include "rins_io/messages.hpp"
#include "rins_io/unit_commands.hpp"

namespace hilt::rins_io {

struct CommandOptions {
  std::chrono::milliseconds ack_timeout{250};  // per attempt (the unit answers within a cycle)
  int attempts = 3;                            // sends of the same command before giving up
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

  // Sends `command` and returns once the unit replies with result 0. Throws CommandError
  // ("SET_SCHEME refused by unit: value out of range", "STOP: no ACK from unit on ... after 3
  // attempts of 250 ms") or LinkError when the link is lost. A refusal is not retried.
  void send(const Command& command);
  // Receives for at most `timeout` with no command pending (the capture loop between commands).
  std::size_t poll(std::chrono::milliseconds timeout) { return pump_.poll(timeout); }

  const LinkStats& stats() const noexcept { return pump_.stats(); }
  LinkPump& pump() noexcept { return pump_; }
  const CommandOptions& options() const noexcept { return options_; }

 private:
  CommandOptions options_;
  Link& link_;
  LinkPump pump_;
  SerialCommands serial_;
  UnitCommands& commands_;
};

}  // namespace hilt::rins_io
