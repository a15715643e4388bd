#pragma once
// An absolute gimbal encoder of 2^26 counts per revolution with the errors a real one has:
// hysteresis (the reading error depends on the last direction of motion; before any motion the
// encoder behaves as after forward motion) and a first-harmonic installation error.
//   reading = true + offset(direction) + amplitude * sin(true + phase), rounded to the nearest
//   count and wrapped to [0, 2^26).
// offset = +hysteresis/2 after forward motion and -hysteresis/2 after backward motion, so that
// hysteresis_deg is the forward minus the backward reading error (the h of the stair fit
// 2 w dt_ge + h). The reference generator's FWD/BWD offsets are subtracted: FWD = -h/2, BWD = +h/2.
#include <cstdint>

namespace hilt::sim {

struct EncoderErrors {
  double hysteresis_deg = 0.0;    // forward minus backward reading error
  double harmonic_amp_deg = 0.0;  // first-harmonic installation error
  double harmonic_phase_deg = 0.0;
  // A latency that grows with the speed (a reading of the angle this much later per deg/s of the
  // axis' rate, on top of dt_ge): the stair 2 w dt_ge is then not proportional to the rate.
  double delay_per_dps_s = 0.0;
};

class EncoderModel {
 public:
  static constexpr std::uint32_t kCountsPerRev = 1u << 26;

  explicit EncoderModel(const EncoderErrors& errors = {}) noexcept : errors_(errors) {}

  // Reading for a true angle (any unwrapped degrees) and the true rate at the same instant.
  std::uint32_t read(double true_angle_deg, double rate_dps) noexcept;

  static double counts_to_deg(std::uint32_t counts) noexcept {
    return static_cast<double>(counts) * (360.0 / kCountsPerRev);
  }

 private:
  EncoderErrors errors_;
  bool last_forward_ = true;
};

}  // namespace hilt::sim
