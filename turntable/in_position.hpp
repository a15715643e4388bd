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

// InPositionRule is in turntable.hpp (a driver adds its part of the rule, Turntable::done_rule).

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
