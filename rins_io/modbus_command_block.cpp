#include "rins_io/modbus_command_block.hpp"

#include <fmt/format.h>

#include <vector>

#include "rins_io/codec.hpp"
#include "rins_io/rins_mb1.hpp"

namespace hilt::rins_io {
namespace {

constexpr int kWriteAttempts = 3;

}  // namespace

void ModbusCommandBlock::send(const Command& command) {
  const std::uint8_t id = message_id(command);
  const std::string name(message_name(id));
  std::vector<std::uint8_t> frame;
  encode(command, frame);
  const std::span<const std::uint8_t> payload(frame.data() + kHeaderBytes, frame[3]);
  const auto seq = static_cast<std::uint16_t>(sequence_ + 1);
  std::vector<std::uint16_t> block{id, seq};
  for (std::size_t i = 0; i < payload.size(); i += 2) {
    const std::uint16_t low = i + 1 < payload.size() ? payload[i + 1] : 0;
    block.push_back(static_cast<std::uint16_t>((payload[i] << 8) | low));
  }
  pending_.reset();
  reply_.reset();
  bool done = false;
  for (int attempt = 0; attempt < kWriteAttempts && !done; ++attempt) {
    int errnum = 0;
    done = client_.attempt(
        [&](modbus_t* c) {
          return modbus_write_registers(c, mb1::kCommand, static_cast<int>(block.size()),
                                        block.data());
        },
        errnum);
    if (done) break;
    if (const int code = modbus::exception_code(errnum)) {
      if (code == MODBUS_EXCEPTION_SLAVE_OR_SERVER_BUSY) return;  // booting: no reply, resent
      throw LinkError(fmt::format("Modbus unit on {}: {}: command block (registers {}-{}): {}",
                                  spec_, name, mb1::kCommand, mb1::kCommand + block.size() - 1,
                                  modbus::error_text(errnum)));
    }
    done = result_of(seq).has_value();  // the reply was lost, maybe not the write
  }
  sequence_ = seq;  // even unanswered: the unit may have executed it
  if (!done) return;
  pending_ = seq;
  pending_id_ = id;
  note_(LinkEventKind::kCommand, fmt::format("{} sequence {}", name, seq));
}

std::optional<AckResult> ModbusCommandBlock::reply() {
  if (reply_ || !pending_) return reply_;
  const std::optional<std::uint16_t> result = result_of(*pending_);
  if (!result) return std::nullopt;
  reply_ = static_cast<AckResult>(*result);
  ++executed_;
  note_(LinkEventKind::kCommandReply, fmt::format("{} sequence {}: {}", message_name(pending_id_),
                                                  *pending_, ack_result_text(*reply_)));
  return reply_;
}

// The result (451) once 450 holds `sequence`.
std::optional<std::uint16_t> ModbusCommandBlock::result_of(std::uint16_t sequence) {
  std::uint16_t r[2] = {};
  int errnum = 0;
  if (!client_.attempt(
          [&](modbus_t* c) { return modbus_read_registers(c, mb1::kLastSequence, 2, r); }, errnum))
    return std::nullopt;
  if (r[0] != sequence) return std::nullopt;
  return r[1];
}

}  // namespace hilt::rins_io
