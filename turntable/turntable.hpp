#pragma once
// The narrow interface every turntable driver implements (ModbusTurntable over libmodbus,
// AclTurntable for ACUTROL3000 controllers, SimTurntable on the sim/ world; docs/turntable.md
// "Drivers"). Procedures talk to this, never to a backend.
// All angles in degrees, rates in deg/s, accelerations in deg/s^2. Errors throw hilt::Error
// (or a derived type) naming the operation, register or device.
#include <array>
#include <optional>
#include <string>

namespace hilt::turntable {

enum class Axis : int { kOuter = 0, kMiddle = 1, kInner = 2 };  // azimuth, pitch, roll
inline constexpr int kAxisCount = 3;

struct AxisStatus {
  double position_deg = 0;  // [0, 360)
  double rate_dps = 0;
  bool in_position = false;
  bool moving = false;
  bool limit = false;
  bool fault = false;
};

struct TurntableStatus {
  bool ready = false;
  bool all_in_position = false;
  bool any_moving = false;
  bool fault = false;
  bool emergency_stop = false;
  bool remote_enabled = false;
  // hilt had remote control (enabled, confirmed) and the controller no longer reports it: it
  // rebooted, or someone took it to local. A fault: nothing hilt commands is carried out any more.
  bool remote_lost = false;
  int fault_code = 0;      // TT-MB-1 fault codes (0 none, 1 following error, ..., 7 watchdog)
  std::string fault_name;  // the register map's text for fault_code ("" for none or unknown)
  std::array<AxisStatus, kAxisCount> axes{};
};

struct AxisLimits {
  double max_rate_dps = 0;
  double max_accel_dps2 = 0;
};

struct StationLimits {
  std::array<AxisLimits, kAxisCount> axes{};
};

// The move-done rule's parameters (turntable/in_position.hpp applies them).
struct InPositionRule {
  // Reading against target: above the ICD's 0.0005 deg window plus f32 rounding at 360 deg.
  double tolerance_deg = 0.002;
  // At rest: 0.01 deg/s moves the ICD's 0.0005 deg window in 50 ms.
  double rest_rate_dps = 0.01;
  // Held this long: ten scans of a controller that refreshes its status every 10 ms.
  double dwell_s = 0.1;
  // Also the controller's own done state (AxisStatus::in_position) of every commanded axis, for
  // drivers whose in_position is the controller's profiler state (ACL), not a settled window.
  bool controller_done = false;
};

struct Identity {
  int axis_count = 0;
  int firmware_version = 0;
  std::string description;  // e.g. "Modbus TCP 127.0.0.1:1502 unit 1, map TT-MB-1"
};

class Turntable {
 public:
  virtual ~Turntable() = default;

  virtual void connect() = 0;
  virtual Identity identify() = 0;
  // Checks ready, fault and emergency-stop bits before enabling; starts the heartbeat.
  virtual void enable() = 0;
  virtual void disable() noexcept = 0;
  // Position move; refused (before any register is written) beyond the station's limits.
  virtual void move_to(Axis axis, double position_deg, double max_rate_dps, double accel_dps2) = 0;
  // Moves all three axes at once (one execute): every axis is checked against the station limits
  // before anything is written. Indexed by Axis.
  virtual void move_axes(const std::array<double, kAxisCount>& positions_deg,
                         const std::array<double, kAxisCount>& max_rate_dps,
                         const std::array<double, kAxisCount>& accel_dps2) = 0;
  // Rate mode; refused beyond the station's limits.
  virtual void set_rate(Axis axis, double rate_dps, double accel_dps2) = 0;
  // Decelerate every axis to rest and hold. Never throws (used on every exit path).
  virtual void stop_all() noexcept = 0;
  // Clears a latched fault (e.g. the watchdog's) once its cause is gone.
  virtual void clear_fault() = 0;
  // To wait for a move, use turntable::wait_in_position (in_position.hpp): the one rule.
  virtual TurntableStatus status() = 0;
  // This driver's move-done rule given the caller's: the station's window and dwell and the
  // controller's done state where the driver has them (default: the caller's rule unchanged).
  virtual InPositionRule done_rule(const InPositionRule& requested) const { return requested; }
  // The controller's own (factory) limits when it reports them (after connect()).
  virtual std::optional<StationLimits> controller_limits() { return std::nullopt; }
};

}  // namespace hilt::turntable
