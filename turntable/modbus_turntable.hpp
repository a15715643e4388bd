#pragma once
// The Turntable over Modbus TCP or RTU (libmodbus), driven by a RegisterMap (data).
//
// Threading: one libmodbus context, owned by one I/O thread (a Boost.Asio io_context). Every public
// call is posted to that thread and waited for, and the heartbeat timer (a steady_timer, at least
// every 200 ms while enabled) runs there too, so a single context serves TCP and RTU alike and the
// class may be called from several threads (e.g. stop_all() from a signal handler thread).
//
// Faults: each request has the response timeout (default 0.5 s); a failed request is retried
// `retries` times, each after a reconnect (TCP: a late reply would otherwise leave transaction ids
// mismatched) or a flush and a drain until the line is quiet (RTU); "busy" (exception 6) is asked
// again for 2 s; then ModbusError names the operation, the register and the
// libmodbus error. A Modbus exception answer is not retried. (The policy is modbus::Client's,
// modbus/client.hpp, shared with the unit's Modbus link.)
#include <cstdint>
#include <memory>

#include "core/error.hpp"
#include "modbus/error.hpp"
#include "turntable/modbus_config.hpp"
#include "turntable/turntable.hpp"

namespace hilt::turntable {

using modbus::ModbusError;

class ModbusTurntable final : public Turntable {
 public:
  explicit ModbusTurntable(ModbusOptions options);
  // Stops all axes and disables remote control when still enabled; never throws.
  ~ModbusTurntable() override;
  ModbusTurntable(const ModbusTurntable&) = delete;
  ModbusTurntable& operator=(const ModbusTurntable&) = delete;

  void connect() override;
  Identity identify() override;
  void enable() override;
  void disable() noexcept override;
  void move_to(Axis axis, double position_deg, double max_rate_dps, double accel_dps2) override;
  void move_axes(const std::array<double, kAxisCount>& positions_deg,
                 const std::array<double, kAxisCount>& max_rate_dps,
                 const std::array<double, kAxisCount>& accel_dps2) override;
  void set_rate(Axis axis, double rate_dps, double accel_dps2) override;
  void stop_all() noexcept override;
  void clear_fault() override;
  TurntableStatus status() override;

  const ModbusOptions& options() const noexcept;
  bool enabled() const noexcept;
  std::uint64_t heartbeats_written() const noexcept;
  // Fault drills and tests: stop writing heartbeats while staying enabled (the controller's
  // watchdog should then stop the table and raise fault 7).
  void suspend_heartbeat() noexcept;

 private:
  void refuse_foreign_master(const TurntableStatus& status);
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hilt::turntable
