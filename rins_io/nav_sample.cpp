#include "rins_io/nav_sample.hpp"

namespace hilt::rins_io {

std::int64_t CounterUnwrapper::unwrap(std::uint32_t counter) noexcept {
  if (!started_) {
    started_ = true;
    last_ = counter;
    return last_;
  }
  const auto delta = static_cast<std::int32_t>(counter - static_cast<std::uint32_t>(last_));
  last_ += delta;
  return last_;
}

NavSample to_sample(const NavFrame& f, std::int64_t unwrapped_counter) noexcept {
  NavSample s;
  s.counter = unwrapped_counter;
  s.time_s = static_cast<double>(unwrapped_counter) / kNavRateHz;
  s.status = f.status;
  s.heading_deg = f.heading_deg;
  s.pitch_deg = f.pitch_deg;
  s.roll_deg = f.roll_deg;
  s.vel_east_mps = f.vel_east_mps;
  s.vel_north_mps = f.vel_north_mps;
  s.vel_up_mps = f.vel_up_mps;
  s.lat_deg = f.lat_deg;
  s.lon_deg = f.lon_deg;
  s.height_m = f.height_m;
  s.inner_counts = f.inner_counts;
  s.outer_counts = f.outer_counts;
  s.inner_deg = counts_to_deg(f.inner_counts);
  s.outer_deg = counts_to_deg(f.outer_counts);
  return s;
}

}  // namespace hilt::rins_io
