#pragma once
// The command side of the RINS-MB-1 unit (ICD, Commands), apart from the link's polling: a command
// is one FC 16 of the block at 400 (id, sequence = previous + 1, the RINS-SER-1 payload bytes),
// and its reply is 451 once 450 holds that sequence. ModbusUnitLink owns one beside its poller,
// on the same modbus::Client, and gives it as its command_channel(). Each command and its reply is
// noted as an event of the link ("command", "command_reply"): the line carried no frame for them,
// so the capture's sidecar records them instead.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "modbus/client.hpp"
#include "rins_io/link.hpp"
#include "rins_io/unit_commands.hpp"

namespace hilt::rins_io {

class ModbusCommandBlock final : public UnitCommands {
 public:
  using Note = std::function<void(LinkEventKind kind, std::string detail)>;
  // `spec` names the link in errors; `note` records an event at the link's stream offset.
  ModbusCommandBlock(modbus::Client& client, std::string spec, Note note)
      : client_(client), spec_(std::move(spec)), note_(std::move(note)) {}

  // The sequence number of the unit's last command (register 450, read at open).
  void start_after(std::uint16_t sequence) noexcept { sequence_ = sequence; }
  // Writes the block (a write whose reply is lost is checked on 450 before it is repeated, so a
  // command is not executed twice); an unanswered write leaves no reply to wait for.
  void send(const Command& command) override;
  // One read of 450-451 while the reply is due.
  std::optional<AckResult> reply() override;
  std::uint64_t executed() const noexcept { return executed_; }

 private:
  std::optional<std::uint16_t> result_of(std::uint16_t sequence);

  modbus::Client& client_;
  std::string spec_;
  Note note_;
  std::uint16_t sequence_ = 0;            // of the last command written
  std::optional<std::uint16_t> pending_;  // the sequence whose reply is due
  std::uint8_t pending_id_ = 0;
  std::optional<AckResult> reply_;
  std::uint64_t executed_ = 0;
};

}  // namespace hilt::rins_io
