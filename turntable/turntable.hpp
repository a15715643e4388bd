#pragma once
// The narrow interface every turntable backend implements (ModbusTurntable over libmodbus,
// SimTurntable on the sim/ world). Procedures talk to this, never to a backend.
// All angles in degrees, rates in deg/s, accelerations in deg/s^2. Errors throw hilt::Error
// (or a derived type) naming the operation, register or device.
#include <array>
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
};

}  // namespace hilt::turntable
