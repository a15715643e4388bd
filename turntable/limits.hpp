#pragma once
// A station's motion limits (may be tighter than the table's), checked before any register is
// written: a refused command leaves the controller untouched.
#include <array>
#include <string>

#include "core/error.hpp"
#include "turntable/turntable.hpp"

namespace hilt::turntable {

// AxisLimits and StationLimits are in turntable.hpp (a driver reports its controller's own).

// The reference table's own limits (TT-MB-1: outer 400/500, middle 300/300, inner 500/1000).
StationLimits tt_mb_1_limits();

// A command refused by the station limits (or a non-finite/zero value): nothing was written.
class LimitError : public InputError {
 public:
  using InputError::InputError;
};

// Throw LimitError naming the axis, the value and the limit.
void check_move(const StationLimits& limits, Axis axis, double position_deg, double max_rate_dps,
                double accel_dps2);
void check_rate(const StationLimits& limits, Axis axis, double rate_dps, double accel_dps2);

}  // namespace hilt::turntable
