#pragma once
// The seam between bytes and math: a decoded NAV frame as plain doubles in engineering units, with
// its counter unwrapped past 2^32 and its time taken from the counter (ICD: time = counter / 200
// Hz).
#include <cstdint>

#include "rins_io/messages.hpp"

namespace hilt::rins_io {

struct NavSample {
  std::int64_t counter = 0;  // unwrapped cycle counter
  double time_s = 0;         // counter / kNavRateHz
  std::uint16_t status = 0;
  double heading_deg = 0, pitch_deg = 0, roll_deg = 0;
  double vel_east_mps = 0, vel_north_mps = 0, vel_up_mps = 0;
  double lat_deg = 0, lon_deg = 0, height_m = 0;
  double inner_deg = 0, outer_deg = 0;  // encoder angles in [0, 360)
  std::uint32_t inner_counts = 0, outer_counts = 0;

  int scheme_step() const noexcept { return (status & kStatusStepMask) >> kStatusStepShift; }
};

// Unwraps a 32-bit counter that may wrap: each value is taken as the nearest to the previous one
// (forward jumps up to 2^31 cycles, about 124 days at 200 Hz, are kept as forward).
class CounterUnwrapper {
 public:
  std::int64_t unwrap(std::uint32_t counter) noexcept;

 private:
  bool started_ = false;
  std::int64_t last_ = 0;
};

inline double counts_to_deg(std::uint32_t counts) noexcept {
  return static_cast<double>(counts % kEncoderCountsPerRev) * (360.0 / kEncoderCountsPerRev);
}

NavSample to_sample(const NavFrame& frame, std::int64_t unwrapped_counter) noexcept;

}  // namespace hilt::rins_io
