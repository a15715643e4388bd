#pragma once
// The unit of ICD RINS-MB-1 over Modbus TCP or RTU, as a Link: read_some() yields the RINS-SER-1
// frames the records would have been on a serial line (the payload bytes unchanged), so the capture
// file, the parser, decode, analyze and the report see the one byte path of a serial unit. Its
// commands are typed (command_channel(): the command block and its sequence handshake,
// modbus_command_block.hpp), apart from the polling; each command and its reply is an event of
// the link, not a frame the line never carried.
//
// Polling: one FC 23 transaction writes the acknowledged counter (300-301) and reads the record
// window (200..); a full window is polled again at once, otherwise the next poll waits until the
// window should be full again (2 records of 42 registers: 10 ms at 200 Hz), so the FIFO stays
// nearly empty.
//
// Nothing is lost or delivered twice silently:
//  - a failed poll (timeout, reset, bad reply) is repeated with the same acknowledgement after
//    the modbus::Client's recovery (TCP: reconnect; RTU: drain until the line is silent);
//  - a window that does not start just after the acknowledged counter is checked: older records
//    (a late reply taken for this request's, RTU) are refused and the line drained; a jump that
//    the overflow count explains is FIFO overflow (records lost, counted exactly); any other jump,
//    or a changed boot id, starts a new stream, reported as a LinkEvent at its byte offset;
//  - exception 6 (device busy: the unit boots) is waited out for up to 3 s, then LinkError; any
//    other exception, a wrong ICD revision or record size is a LinkError naming the register.
// A unit that answers nothing for `kLostAfterS` throws LinkError (the run stops the table).
//
// Not thread-safe: one thread reads and writes (as every Link).
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "rins_io/link.hpp"
#include "rins_io/link_spec.hpp"

namespace hilt::rins_io {

struct ModbusUnitStats {
  std::uint64_t polls = 0;          // FC 23 transactions that succeeded
  std::uint64_t full_windows = 0;   // ... with a full window (re-polled at once)
  std::uint64_t records = 0;        // records delivered (re-framed)
  std::uint64_t failed_polls = 0;   // timeouts and bad replies, each repeated
  std::uint64_t stale_replies = 0;  // windows older than the acknowledged counter, refused
  std::uint64_t busy_replies = 0;   // exception 6 answers
  std::uint64_t overflow_lost = 0;  // records the unit's FIFO discarded (its overflow count)
  std::uint64_t counter_jumps = 0;  // jumps with no overflow to explain them
  std::uint64_t restarts = 0;       // boot id changes
  std::uint64_t commands = 0;       // command blocks executed (450 reached their sequence)
};

// What the unit says about itself (registers 0..13).
struct ModbusUnitIdentity {
  std::uint16_t icd_revision = 0;
  std::uint16_t rate_hz = 0;
  std::uint16_t record_registers = 0;
  std::uint16_t fifo_depth = 0;
  std::string serial_number;
  std::uint16_t firmware = 0;
  std::uint16_t boot_id = 0;
};

class ModbusUnitLink final : public Link {
 public:
  static constexpr double kLostAfterS = 5.0;  // no successful poll for this long: link lost
  static constexpr double kBusyForS = 3.0;    // exception 6 for longer than the ICD's 2 s boot

  // Connects and reads the unit's identity; throws LinkError when it cannot connect, when the
  // unit is not RINS-MB-1 (register 0), has a record size that is not 42 or 68 (register 2), or
  // (RTU) cannot carry its rate at this baud rate (InputError, before anything moves).
  explicit ModbusUnitLink(const ModbusSettings& settings);
  ~ModbusUnitLink() override;
  ModbusUnitLink(const ModbusUnitLink&) = delete;
  ModbusUnitLink& operator=(const ModbusUnitLink&) = delete;

  ReadResult read_some(std::span<std::uint8_t> buffer, std::chrono::milliseconds timeout) override;
  // Throws LinkError: the unit takes no bytes (its commands go to command_channel()).
  void write(std::span<const std::uint8_t> bytes) override;
  void close() noexcept override;
  std::string description() const override;
  LinkCounters counters() const override;
  std::vector<LinkEvent> take_events() override;
  UnitCommands* command_channel() noexcept override;

  const ModbusUnitStats& stats() const noexcept;
  const ModbusUnitIdentity& identity() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hilt::rins_io
