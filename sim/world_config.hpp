#pragma once
// Everything that defines a simulated rig, as plain structs with the defaults of the ICD's sensor
// grade and the reference site; validate() names the first bad field.
#include <array>
#include <cstdint>

#include "sim/encoder_model.hpp"
#include "sim/site.hpp"
#include "sim/turntable_model.hpp"

namespace hilt::sim {

struct ImuErrors {
  // Biases; with random_bias_signs each axis' sign is drawn from the seed (the magnitudes stay).
  std::array<double, 3> gyro_bias_dph{0.005, 0.005, 0.005};
  double gyro_arw_dpsh = 0.0005;  // angle random walk, deg/sqrt(h)
  std::array<double, 3> gyro_scale_ppm{0, 0, 0};
  std::array<double, 3> accel_bias_ug{20.0, 20.0, 20.0};
  double accel_vrw_ug_rhz = 5.0;  // velocity random walk, ug/sqrt(Hz)
  std::array<double, 3> accel_scale_ppm{0, 0, 0};
  bool random_bias_signs = true;
};

// Faults of the serial link between the unit and the host (applied to the bytes sent).
struct LinkFaults {
  double bit_error_rate = 0.0;   // probability that a bit is flipped
  double frame_drop_rate = 0.0;  // probability that a NAV/IMU frame is not sent
};

struct WorldConfig {
  Site site;  // position and the table zero's azimuth
  ImuErrors imu;
  EncoderErrors inner_encoder;
  EncoderErrors outer_encoder;
  double encoder_delay_s =
      0.0;  // dt_ge: the encoder paired with gyro time t reads the angle at t + dt_ge
  double accel_delay_s =
      0.0;  // dt_ga: the accelerometer paired with gyro time t measures t - dt_ga
  // Attitude error of the navigation start (and of every NAV_RESET): rotation vector of the
  // computed navigation frame relative to the true one, east, north, up, arcseconds.
  std::array<double, 3> initial_attitude_error_arcsec{0, 0, 0};
  std::uint64_t seed = 1;
  bool imu_frames = false;          // also emit the optional IMU frame each cycle
  std::uint32_t counter_start = 0;  // cycle counter of the first frame (wraps at 2^32)
  std::array<AxisLimits, 3> table_limits = TurntableModel::reference_limits();
  LinkFaults link;

  // Throws hilt::InputError naming the field ("encoder_delay_s: 0.02 outside +-0.01 s").
  void validate() const;
  // Every sensor error off: only the injected delays and the encoder quantisation remain.
  void make_ideal();
};

// Delays the unit and the simulator accept (ICD: compensation within +-10 ms).
inline constexpr double kMaxDelayS = 0.010;

}  // namespace hilt::sim
