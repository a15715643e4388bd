#pragma once
// Time between two NAV points in frame periods, as segmentation and the gyro-encoder fit count
// them to scale their per-frame thresholds over dropped frames.
#include <cstdint>

#include "rins_io/messages.hpp"

namespace hilt::estimation {

// Frame periods between two points dt_s apart, at least one: std::max(1.0, std::round(dt_s *
// 200 Hz)) without the library call that was 5 % of `hilt analyze`'s instructions (for x in
// [1.5, 2^52), floor(x + 0.5) is exact and equals round(x); below 1.5 both give 1).
inline double frame_periods(double dt_s) noexcept {
  const double x = dt_s * rins_io::kNavRateHz;
  return x < 1.5 ? 1.0 : static_cast<double>(static_cast<std::int64_t>(x + 0.5));
}

}  // namespace hilt::estimation
