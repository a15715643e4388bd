#include "sim/sim_options.hpp"

#include <sstream>

#include "core/error.hpp"

namespace hilt::sim {
namespace {

std::string count_text(std::size_t n) {
  return std::to_string(n) + (n == 1 ? " value" : " values");
}

// One value for all three axes, or three (x,y,z); nothing given keeps `value`.
void set_axes(const std::vector<double>& given, const char* field, std::array<double, 3>& value) {
  if (given.empty()) return;
  if (given.size() == 1) {
    value = {given[0], given[0], given[0]};
  } else if (given.size() == 3) {
    value = {given[0], given[1], given[2]};
  } else {
    throw InputError(std::string("sim options: ") + field +
                     ": give one value or three (x,y,z), got " + count_text(given.size()));
  }
}

// AMP_DEG[,PHASE_DEG]; nothing given keeps the encoder's.
void set_harmonic(const std::vector<double>& given, const char* field, EncoderErrors& encoder) {
  if (given.empty()) return;
  if (given.size() > 2)
    throw InputError(std::string("sim options: ") + field + ": give AMP_DEG[,PHASE_DEG], got " +
                     count_text(given.size()));
  encoder.harmonic_amp_deg = given[0];
  encoder.harmonic_phase_deg = given.size() > 1 ? given[1] : 0.0;
}

void set_imu(const SimOptions& o, ImuErrors& imu) {
  set_axes(o.gyro_bias_dph, "gyro_bias_dph", imu.gyro_bias_dph);
  set_axes(o.gyro_scale_ppm, "gyro_scale_ppm", imu.gyro_scale_ppm);
  set_axes(o.accel_bias_ug, "accel_bias_ug", imu.accel_bias_ug);
  set_axes(o.accel_scale_ppm, "accel_scale_ppm", imu.accel_scale_ppm);
  if (o.gyro_arw_dpsh) imu.gyro_arw_dpsh = *o.gyro_arw_dpsh;
  if (o.accel_vrw_ug_rhz) imu.accel_vrw_ug_rhz = *o.accel_vrw_ug_rhz;
  if (o.fixed_bias_signs) imu.random_bias_signs = false;
}

void set_encoders(const SimOptions& o, WorldConfig& c) {
  if (o.hysteresis_deg) c.inner_encoder.hysteresis_deg = *o.hysteresis_deg;
  if (o.outer_hysteresis_deg) c.outer_encoder.hysteresis_deg = *o.outer_hysteresis_deg;
  set_harmonic(o.encoder_harmonic, "encoder_harmonic", c.inner_encoder);
  set_harmonic(o.outer_encoder_harmonic, "outer_encoder_harmonic", c.outer_encoder);
  c.inner_encoder.delay_per_dps_s = o.encoder_delay_per_dps_s;
}

}  // namespace

WorldConfig world_config(const SimOptions& o) {
  WorldConfig c;
  if (o.ideal) c.make_ideal();
  c.site = o.site;
  c.site.table_zero_azimuth_deg += o.table_zero_error_deg;
  c.encoder_delay_s = o.encoder_delay_s;
  c.accel_delay_s = o.accel_delay_s;
  set_encoders(o, c);
  set_imu(o, c.imu);
  if (!o.initial_attitude_error_arcsec.empty()) {
    if (o.initial_attitude_error_arcsec.size() != 3)
      throw InputError("sim options: initial_attitude_error_arcsec: give E,N,U, got " +
                       count_text(o.initial_attitude_error_arcsec.size()));
    const auto& e = o.initial_attitude_error_arcsec;
    c.initial_attitude_error_arcsec = {e[0], e[1], e[2]};
  }
  c.seed = o.seed;
  c.imu_frames = o.imu_frames;
  c.counter_start = o.counter_start;
  c.link.bit_error_rate = o.bit_error_rate;
  c.link.frame_drop_rate = o.frame_drop_rate;
  c.validate();
  return c;
}

std::string describe(const SimOptions& o) {
  std::ostringstream out;
  out << "seed " << o.seed << ", encoder delay " << o.encoder_delay_s << " s, accelerometer delay "
      << o.accel_delay_s << " s";
  if (o.hysteresis_deg.value_or(0) != 0) out << ", hysteresis " << *o.hysteresis_deg << " deg";
  if (!o.encoder_harmonic.empty() && o.encoder_harmonic[0] != 0)
    out << ", encoder harmonic " << o.encoder_harmonic[0] << " deg";
  if (o.encoder_delay_per_dps_s != 0)
    out << ", encoder latency " << o.encoder_delay_per_dps_s << " s per deg/s";
  if (o.gyro_arw_dpsh) out << ", gyro ARW " << *o.gyro_arw_dpsh << " deg/sqrt(h)";
  if (o.accel_vrw_ug_rhz) out << ", accelerometer VRW " << *o.accel_vrw_ug_rhz << " ug/sqrt(Hz)";
  if (o.ideal) out << ", ideal sensors";
  if (o.bit_error_rate != 0) out << ", bit error rate " << o.bit_error_rate;
  if (o.frame_drop_rate != 0) out << ", frame drop rate " << o.frame_drop_rate;
  return out.str();
}

}  // namespace hilt::sim
