#pragma once
// The simulated rig as a user describes it: `hilt sim --...` and `hilt run --sim-...` fill this one
// struct, and world_config() is the one mapping to the physics (WorldConfig). An option left unset
// keeps the ICD grade's value (WorldConfig's defaults); `ideal` turns every sensor error off first,
// and the options given still apply on top.
//
// Defaults: the reference paper's asynchronies (dt_ge 3.5e-4 s, dt_ga 5.2e-4 s), which every
// figure in README and docs/ was made with, the ICD grade, the reference site (40 N, 116 E, 50 m).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/site.hpp"
#include "sim/world_config.hpp"

namespace hilt::sim {

struct SimOptions {
  double encoder_delay_s = 3.5e-4;  // dt_ge: encoder leads when positive
  double accel_delay_s = 5.2e-4;    // dt_ga: accelerometer lags when positive
  bool ideal = false;               // every sensor error off except the delays and quantisation
  std::optional<double> hysteresis_deg;        // inner encoder, forward minus backward
  std::optional<double> outer_hysteresis_deg;  // outer encoder
  std::vector<double> encoder_harmonic;        // inner encoder AMP_DEG[,PHASE_DEG]
  std::vector<double> outer_encoder_harmonic;  // outer encoder AMP_DEG[,PHASE_DEG]
  // Inner encoder latency growing with the rate, s per deg/s (a stair not proportional to it).
  double encoder_delay_per_dps_s = 0.0;
  // IMU errors: one value for all three axes, or x,y,z; empty: the grade's.
  std::vector<double> gyro_bias_dph, gyro_scale_ppm, accel_bias_ug, accel_scale_ppm;
  std::optional<double> gyro_arw_dpsh, accel_vrw_ug_rhz;
  bool fixed_bias_signs = false;                      // the biases' signs as given, not drawn
  std::vector<double> initial_attitude_error_arcsec;  // E,N,U; empty: none
  std::uint64_t seed = 1;
  Site site;
  // Where the unit really stands: the true table zero minus site.table_zero_azimuth_deg (to
  // rehearse a wrong station file).
  double table_zero_error_deg = 0.0;
  bool imu_frames = false;
  std::uint32_t counter_start = 0;
  double bit_error_rate = 0.0;
  double frame_drop_rate = 0.0;
};

// Throws hilt::InputError naming the field ("gyro_bias_dph: give one value or three (x,y,z), got
// 2"; WorldConfig::validate's "encoder_delay_s = 0.5: must be within [-0.01, 0.01]").
WorldConfig world_config(const SimOptions& options);

// "seed 1, encoder delay 0.00035 s, accelerometer delay 0.00052 s" and the errors switched on,
// for logs and the run's record.
std::string describe(const SimOptions& options);

}  // namespace hilt::sim
