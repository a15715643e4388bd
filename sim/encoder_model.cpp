#include "sim/encoder_model.hpp"

#include <cmath>

#include "core/angles.hpp"
#include "sim/rotations.hpp"

namespace hilt::sim {

std::uint32_t EncoderModel::read(double true_angle_deg, double rate_dps) noexcept {
  if (rate_dps > 0.0) last_forward_ = true;
  if (rate_dps < 0.0) last_forward_ = false;
  const double wrapped = wrap_360(true_angle_deg);
  double reading = wrapped + (last_forward_ ? 0.5 : -0.5) * errors_.hysteresis_deg;
  if (errors_.harmonic_amp_deg != 0.0) {
    reading +=
        errors_.harmonic_amp_deg * std::sin((wrapped + errors_.harmonic_phase_deg) * kDegToRad);
  }
  const double counts = std::nearbyint(wrap_360(reading) * (kCountsPerRev / 360.0));
  return static_cast<std::uint32_t>(static_cast<std::int64_t>(counts) % kCountsPerRev);
}

}  // namespace hilt::sim
