#include "turntable/limits.hpp"

#include <fmt/format.h>

#include <cmath>

#include "turntable/register_map.hpp"

namespace hilt::turntable {

StationLimits tt_mb_1_limits() {
  StationLimits limits;
  limits.axes = {AxisLimits{400, 500}, AxisLimits{300, 300}, AxisLimits{500, 1000}};
  return limits;
}

namespace {
const AxisLimits& axis_limits(const StationLimits& limits, Axis axis) {
  return limits.axes[static_cast<std::size_t>(axis)];
}

void check_accel(const AxisLimits& lim, Axis axis, double accel_dps2, const char* what) {
  if (!std::isfinite(accel_dps2) || accel_dps2 <= 0)
    throw LimitError(fmt::format("{} axis {}: acceleration {} deg/s^2 must be positive", what,
                                 axis_name(axis), accel_dps2));
  if (accel_dps2 > lim.max_accel_dps2)
    throw LimitError(
        fmt::format("{} axis {}: acceleration {} deg/s^2 exceeds the station limit {} deg/s^2 "
                    "(nothing written)",
                    what, axis_name(axis), accel_dps2, lim.max_accel_dps2));
}
}  // namespace

void check_move(const StationLimits& limits, Axis axis, double position_deg, double max_rate_dps,
                double accel_dps2) {
  const AxisLimits& lim = axis_limits(limits, axis);
  if (!std::isfinite(position_deg))
    throw LimitError(
        fmt::format("move axis {}: position {} is not a number", axis_name(axis), position_deg));
  if (!std::isfinite(max_rate_dps) || max_rate_dps <= 0)
    throw LimitError(
        fmt::format("move axis {}: rate {} deg/s must be positive", axis_name(axis), max_rate_dps));
  if (max_rate_dps > lim.max_rate_dps)
    throw LimitError(fmt::format(
        "move axis {}: rate {} deg/s exceeds the station limit {} deg/s (nothing written)",
        axis_name(axis), max_rate_dps, lim.max_rate_dps));
  check_accel(lim, axis, accel_dps2, "move");
}

void check_rate(const StationLimits& limits, Axis axis, double rate_dps, double accel_dps2) {
  const AxisLimits& lim = axis_limits(limits, axis);
  if (!std::isfinite(rate_dps))
    throw LimitError(
        fmt::format("rate axis {}: rate {} is not a number", axis_name(axis), rate_dps));
  if (std::abs(rate_dps) > lim.max_rate_dps)
    throw LimitError(fmt::format(
        "rate axis {}: rate {} deg/s exceeds the station limit {} deg/s (nothing written)",
        axis_name(axis), rate_dps, lim.max_rate_dps));
  check_accel(lim, axis, accel_dps2, "rate");
}

}  // namespace hilt::turntable
