// The one mapping from the user's description of the simulated rig (hilt sim / hilt run --sim-...)
// to the world's physics: defaults, the ideal switch, one-or-three axis values, clear errors.
#include "sim/sim_options.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.hpp"

namespace hilt::sim {
namespace {

using ::testing::HasSubstr;

std::string error_of(const SimOptions& o) {
  try {
    world_config(o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SimOptions, DefaultsAreThePapersDelaysOnTheIcdGradeAtTheReferenceSite) {
  const WorldConfig c = world_config(SimOptions{});
  const WorldConfig grade;
  EXPECT_EQ(c.encoder_delay_s, 3.5e-4);
  EXPECT_EQ(c.accel_delay_s, 5.2e-4);
  EXPECT_EQ(c.imu.gyro_bias_dph, grade.imu.gyro_bias_dph);
  EXPECT_EQ(c.imu.accel_vrw_ug_rhz, grade.imu.accel_vrw_ug_rhz);
  EXPECT_TRUE(c.imu.random_bias_signs);
  EXPECT_EQ(c.site.lat_deg, 40.0);
  EXPECT_EQ(c.site.lon_deg, 116.0);
  EXPECT_EQ(c.site.height_m, 50.0);
  EXPECT_EQ(c.site.table_zero_azimuth_deg, 0.0);
  EXPECT_EQ(c.seed, 1u);
}

TEST(SimOptions, IdealFirstThenEveryOptionGiven) {
  SimOptions o;
  o.ideal = true;
  o.hysteresis_deg = 1e-3;
  o.accel_bias_ug = {1, 2, 3};
  o.gyro_bias_dph = {0.01};
  o.encoder_harmonic = {0.002};
  o.outer_encoder_harmonic = {0.003, 45};
  const WorldConfig c = world_config(o);
  EXPECT_EQ(c.imu.gyro_arw_dpsh, 0.0);  // ideal
  EXPECT_EQ(c.imu.accel_vrw_ug_rhz, 0.0);
  EXPECT_EQ(c.inner_encoder.hysteresis_deg, 1e-3);  // given
  EXPECT_EQ(c.imu.accel_bias_ug, (std::array<double, 3>{1, 2, 3}));
  EXPECT_EQ(c.imu.gyro_bias_dph, (std::array<double, 3>{0.01, 0.01, 0.01}));
  EXPECT_EQ(c.inner_encoder.harmonic_amp_deg, 0.002);
  EXPECT_EQ(c.inner_encoder.harmonic_phase_deg, 0.0);
  EXPECT_EQ(c.outer_encoder.harmonic_phase_deg, 45.0);
}

TEST(SimOptions, TheTableZeroErrorMovesTheTrueTableZero) {
  SimOptions o;
  o.site.table_zero_azimuth_deg = 20;
  o.table_zero_error_deg = 0.5;
  EXPECT_EQ(world_config(o).site.table_zero_azimuth_deg, 20.5);
}

TEST(SimOptions, BadValuesNameTheField) {
  SimOptions two_axes;
  two_axes.gyro_bias_dph = {1, 2};
  EXPECT_THAT(error_of(two_axes), HasSubstr("gyro_bias_dph: give one value or three (x,y,z), "
                                            "got 2 values"));
  SimOptions harmonic;
  harmonic.encoder_harmonic = {0.1, 2, 3};
  EXPECT_THAT(error_of(harmonic), HasSubstr("encoder_harmonic: give AMP_DEG[,PHASE_DEG]"));
  SimOptions delay;
  delay.encoder_delay_s = 0.5;
  EXPECT_THAT(error_of(delay), HasSubstr("encoder_delay_s = 0.5: must be within [-0.01, 0.01]"));
  SimOptions attitude;
  attitude.initial_attitude_error_arcsec = {1, 2};
  EXPECT_THAT(error_of(attitude), HasSubstr("initial_attitude_error_arcsec: give E,N,U"));
}

TEST(SimOptions, DescribeNamesTheSeedTheDelaysAndTheErrorsSwitchedOn) {
  SimOptions o;
  EXPECT_EQ(describe(o), "seed 1, encoder delay 0.00035 s, accelerometer delay 0.00052 s");
  o.seed = 7;
  o.hysteresis_deg = 0.001;
  o.ideal = true;
  o.frame_drop_rate = 0.01;
  EXPECT_EQ(describe(o),
            "seed 7, encoder delay 0.00035 s, accelerometer delay 0.00052 s, hysteresis 0.001 deg, "
            "ideal sensors, frame drop rate 0.01");
}

}  // namespace
}  // namespace hilt::sim
