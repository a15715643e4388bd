#pragma once
// The unit's commands, typed: a command goes out, the unit's reply (its ACK result) comes back or
// does not. Two ways to the unit implement it: the serial encoding (SerialCommands: RINS-SER-1, a
// command frame written to the link, the ACK frame found in the unit's stream) and the Modbus
// command block (RINS-MB-1: ModbusUnitLink::command_channel(), modbus_command_block.hpp). The
// caller (the run's unit session, CommandClient) owns the waiting, the timeout and the retries.
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "rins_io/messages.hpp"
#include "rins_io/stream_parser.hpp"

namespace hilt::rins_io {

class UnitCommands {
 public:
  virtual ~UnitCommands() = default;
  // Sends one attempt of `command`; the reply to an earlier one no longer counts. Throws LinkError
  // when the link is lost (and LinkError naming the register for a Modbus exception).
  virtual void send(const Command& command) = 0;
  // The unit's reply to the command sent last, once it has come (asked again and again while the
  // caller waits: it must be cheap, and never blocks for long).
  virtual std::optional<AckResult> reply() = 0;
};

// RINS-SER-1: commands are frames on the line, replies are ACK frames in the unit's stream (the
// ICD's ACK carries only the command id, so a reply is matched to the pending command by id). It
// reads the stream as a FrameHandler of the stream's LinkPump.
class SerialCommands final : public UnitCommands, public FrameHandler {
 public:
  using Writer = std::function<void(std::span<const std::uint8_t> frame)>;
  // `write` puts a whole command frame on the line (Link::write, the simulated unit's input).
  explicit SerialCommands(Writer write) : write_(std::move(write)) {}

  void send(const Command& command) override;
  std::optional<AckResult> reply() override { return reply_; }
  void on_frame(const RawFrame& frame) override;

 private:
  Writer write_;
  std::vector<std::uint8_t> frame_;
  std::optional<std::uint8_t> pending_;
  std::optional<AckResult> reply_;
};

}  // namespace hilt::rins_io
