#pragma once
// The simulated unit's RINS-MB-1 Modbus server (`hilt sim --unit-modbus-port P`, or RTU over a
// pty): beside the serial stream server (unit_stream_server.hpp), fed with the same bytes. The
// unit's RINS-SER-1 frames it is given (on_bytes) become records in a FIFO exactly as the ICD
// says (depth, overflow count, boot id, the record window and its acknowledgement, the command
// block and its sequence handshake on 450/451); a command block write becomes the RINS-SER-1
// command frame for the simulated unit, and the unit's ACK sets 450/451. The record payloads are
// the serial payload bytes unchanged (until a restart drill renumbers the counters).
//
// Fault drills: a fraction of replies dropped (the request is executed, the reply never sent), a
// fraction of replies delayed by S seconds (wall time), a restart at S seconds of rig time (the
// FIFO emptied, exception 6 for `boot_s` of rig time, a new boot id, the counter restarting at an
// arbitrary value, the overflow count 0), and a unit that fails for good at S seconds of rig time:
// every request answered with exception 4 (server device failure), or none answered at all.
//
// Threading: one server thread of its own answers requests; on_bytes() is called by the loop that
// advances the world (another thread); the FIFO and registers are behind one mutex. Commands go to
// `to_unit` from the server thread, outside that mutex.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "rins_io/byte_sink.hpp"

namespace hilt::sim {

struct UnitModbusOptions {
  enum class Transport { kTcp, kPty };
  Transport transport = Transport::kTcp;
  int tcp_port = 0;         // kTcp: 127.0.0.1:PORT, 0 picks a free one (description() tells)
  std::string pty_symlink;  // kPty: also make this path a symlink to the device
  int unit_id = 1;
  int fifo_depth = 4000;            // records (20 s at 200 Hz)
  bool imu_available = false;       // the unit sends IMU frames (register 310 bit 1 may be set)
  std::uint32_t counter_start = 0;  // the world's first counter (register 100 before any record)
  std::string serial_number = "SIM-RINS-MB-1";
  std::uint16_t firmware = 0x0100;
  // Drills.
  double drop_replies = 0.0;           // fraction of requests left unanswered, [0, 1)
  double reply_delay_s = 0.0;          // this late ...
  double delay_fraction = 1.0;         // ... for this fraction of replies
  std::optional<double> restart_at_s;  // rig seconds after the first record
  double boot_s = 1.0;                 // rig seconds of exception 6 after the restart
  std::optional<double> fail_at_s;     // rig seconds after the first record: exception 4 from then
  std::optional<double> silent_at_s;   // rig seconds after the first record: no reply from then
  std::uint64_t seed = 1;
  void validate() const;  // InputError naming the option
};

struct UnitModbusCounters {
  std::uint64_t requests = 0, dropped = 0, delayed = 0, exceptions = 0;
  std::uint64_t records = 0, overflowed = 0, restarts = 0, commands = 0;
};

class UnitModbusServer final : public rins_io::ByteSink {
 public:
  // Binds 127.0.0.1:PORT or opens the pty, and starts serving; throws hilt::Error naming what
  // failed. `to_unit` receives the command frames (the simulated unit's input).
  UnitModbusServer(const UnitModbusOptions& options, rins_io::ByteSink& to_unit);
  ~UnitModbusServer() override;
  UnitModbusServer(const UnitModbusServer&) = delete;
  UnitModbusServer& operator=(const UnitModbusServer&) = delete;

  // The unit's RINS-SER-1 bytes (NAV, IMU, ACK frames).
  void on_bytes(std::span<const std::uint8_t> bytes) override;

  // The link spec a host gives `hilt capture --link`: "modbus-tcp:127.0.0.1:PORT?unit=1" or
  // "modbus-rtu:/dev/pts/N?baud=460800&unit=1".
  const std::string& link_spec() const noexcept;
  int port() const noexcept;
  UnitModbusCounters counters() const;
  std::uint16_t boot_id() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hilt::sim
