#pragma once
// The one rule for "a move is done", used by every caller (`hilt turntable`, the procedures'
// engine, the tests): every axis commanded to a position reads within `tolerance_deg` of its
// target, every axis is at rest (|rate| <= rest_rate_dps), and both have held at every status read
// for `dwell_s` of clock time. Never from the controller's in-position bits alone: right after an
// execute a controller may still report the state before it (its status refreshes a scan later),
// and an overshoot passes through the target at speed.
#include <array>
#include <functional>
#include <limits>

#include "core/clock.hpp"
#include "turntable/turntable.hpp"

namespace hilt::turntable {

// Commanded position per axis (indexed by Axis), deg; kAnyPosition: that axis need only be at
// rest (an axis the move did not command).
using AxisTargets = std::array<double, kAxisCount>;
inline constexpr double kAnyPosition = std::numeric_limits<double>::quiet_NaN();

struct InPositionRule {
  // Reading against target: above the ICD's 0.0005 deg window plus f32 rounding at 360 deg.
  double tolerance_deg = 0.002;
  // At rest: 0.01 deg/s moves the ICD's 0.0005 deg window in 50 ms.
  double rest_rate_dps = 0.01;
  // Held this long: ten scans of a controller that refreshes its status every 10 ms.
  double dwell_s = 0.1;
};

// Status reads in time order in, "done" out: the rule's state for one move.
class InPositionTracker {
 public:
  explicit InPositionTracker(const AxisTargets& targets_deg, InPositionRule rule = {}) noexcept;
  // Feeds the read taken at clock time now_s; returns done().
  bool update(const TurntableStatus& status, double now_s) noexcept;
  bool done() const noexcept { return done_; }
  // Whether one read satisfies the position and rest conditions (without the dwell).
  bool satisfied_by(const TurntableStatus& status) const noexcept;

 private:
  AxisTargets targets_deg_;
  InPositionRule rule_;
  bool holding_ = false;  // the reads since holding_since_s_ all satisfied the rule
  double holding_since_s_ = 0;
  bool done_ = false;
};

struct InPositionWait {
  InPositionRule rule;
  double poll_s = 0.05;  // clock time between status reads
  // Sees every status read before the fault check (a live display; abort checks that throw).
  std::function<void(const TurntableStatus&)> on_status;
};

// Reads table.status() every poll_s of `clock` until the move is done (true) or timeout_s has
// passed (false). A fault or an emergency stop throws FaultError ("wait in position: ...").
bool wait_in_position(Turntable& table, Clock& clock, const AxisTargets& targets_deg,
                      double timeout_s, const InPositionWait& options = {});

}  // namespace hilt::turntable
