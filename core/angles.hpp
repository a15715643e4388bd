#pragma once
// Degrees and radians, and angle wrapping in degrees: the one copy every folder uses. Both ranges
// are half-open, so each angle has exactly one representative and a round trip through either is
// stable:
//   wrap_360: [0, 360)      (360 -> 0, -90 -> 270)
//   wrap_180: [-180, 180)   (180 -> -180, 190 -> -170); for the difference of two angles.
// Inline: the simulator calls them for every encoder reading of every navigation cycle.
#include <cmath>
#include <numbers>

namespace hilt {

inline constexpr double kDegToRad = std::numbers::pi / 180.0;
inline constexpr double kRadToDeg = 180.0 / std::numbers::pi;

inline double wrap_360(double deg) noexcept {
  if (deg >= 0.0 && deg < 360.0) return deg;  // what fmod returns, without its cost
  double w = std::fmod(deg, 360.0);
  if (w < 0) w += 360.0;
  if (w >= 360.0) w -= 360.0;  // a tiny negative w rounds to 360 above
  return w;
}

inline double wrap_180(double deg) noexcept { return wrap_360(deg + 180.0) - 180.0; }

}  // namespace hilt
