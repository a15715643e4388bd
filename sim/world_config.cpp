#include "sim/world_config.hpp"

#include <cmath>
#include <sstream>
#include <string>

#include "core/error.hpp"

namespace hilt::sim {
namespace {

[[noreturn]] void bad(const std::string& field, double value, const std::string& rule) {
  std::ostringstream os;
  os << "world config: " << field << " = " << value << ": " << rule;
  throw InputError(os.str());
}

void check_finite(const std::string& field, double value) {
  if (!std::isfinite(value)) bad(field, value, "must be a finite number");
}

void check_range(const std::string& field, double value, double lo, double hi) {
  check_finite(field, value);
  if (value < lo || value > hi) {
    std::ostringstream os;
    os << "must be within [" << lo << ", " << hi << "]";
    bad(field, value, os.str());
  }
}

void check_axes(const std::string& field, const std::array<double, 3>& v, double lo, double hi) {
  for (int i = 0; i < 3; ++i) check_range(field + "[" + std::to_string(i) + "]", v[i], lo, hi);
}

void check_encoder(const std::string& name, const EncoderErrors& e) {
  check_range(name + ".hysteresis_deg", e.hysteresis_deg, -1.0, 1.0);
  check_range(name + ".harmonic_amp_deg", e.harmonic_amp_deg, -1.0, 1.0);
  check_range(name + ".harmonic_phase_deg", e.harmonic_phase_deg, -360.0, 360.0);
  check_range(name + ".delay_per_dps_s", e.delay_per_dps_s, -1e-4, 1e-4);
}

}  // namespace

void WorldConfig::validate() const {
  check_range("site.lat_deg", site.lat_deg, -89.0, 89.0);
  check_range("site.lon_deg", site.lon_deg, -180.0, 360.0);
  check_range("site.height_m", site.height_m, -1000.0, 10000.0);
  check_axes("imu.gyro_bias_dph", imu.gyro_bias_dph, -100.0, 100.0);
  check_range("imu.gyro_arw_dpsh", imu.gyro_arw_dpsh, 0.0, 10.0);
  check_axes("imu.gyro_scale_ppm", imu.gyro_scale_ppm, -1e5, 1e5);
  check_axes("imu.accel_bias_ug", imu.accel_bias_ug, -1e5, 1e5);
  check_range("imu.accel_vrw_ug_rhz", imu.accel_vrw_ug_rhz, 0.0, 1e4);
  check_axes("imu.accel_scale_ppm", imu.accel_scale_ppm, -1e5, 1e5);
  check_encoder("inner_encoder", inner_encoder);
  check_encoder("outer_encoder", outer_encoder);
  check_range("encoder_delay_s", encoder_delay_s, -kMaxDelayS, kMaxDelayS);
  check_range("accel_delay_s", accel_delay_s, -kMaxDelayS, kMaxDelayS);
  // The world plans at most kMaxDelayS ahead: the latency at the ICD's fastest inner rate too.
  check_range("encoder_delay_s + 60 deg/s * inner_encoder.delay_per_dps_s",
              encoder_delay_s + 60.0 * inner_encoder.delay_per_dps_s, -kMaxDelayS, kMaxDelayS);
  check_axes("initial_attitude_error_arcsec", initial_attitude_error_arcsec, -36000.0, 36000.0);
  check_range("site.table_zero_azimuth_deg", site.table_zero_azimuth_deg, -360.0, 360.0);
  for (int k = 0; k < 3; ++k) {
    const std::string axis = "table_limits[" + std::to_string(k) + "]";
    check_range(axis + ".max_rate_dps", table_limits[k].max_rate_dps, 1e-6, 1e4);
    check_range(axis + ".max_accel_dps2", table_limits[k].max_accel_dps2, 1e-6, 1e5);
  }
  check_range("link.bit_error_rate", link.bit_error_rate, 0.0, 0.01);
  check_range("link.frame_drop_rate", link.frame_drop_rate, 0.0, 0.5);
}

void WorldConfig::make_ideal() {
  imu.gyro_bias_dph = {0, 0, 0};
  imu.gyro_arw_dpsh = 0;
  imu.gyro_scale_ppm = {0, 0, 0};
  imu.accel_bias_ug = {0, 0, 0};
  imu.accel_vrw_ug_rhz = 0;
  imu.accel_scale_ppm = {0, 0, 0};
  inner_encoder = {};
  outer_encoder = {};
  initial_attitude_error_arcsec = {0, 0, 0};
}

}  // namespace hilt::sim
