// The precision plan's standard errors against those the estimators achieve on the
// simulator, at the ICD grade and at 3x and 10x its random walks, after 1 and 4 blocks of one cycle
// at 1, 6 and 12 deg/s (the targeted acceptance scheme's geometry).
// Seeds per case: HILT_ACCURACY_SEEDS (default 2; the check is stated for 20:
// `HILT_ACCURACY_SEEDS=20 ctest -L accuracy`).
#include <gtest/gtest.h>

#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <cstdlib>

#include "estimation/precision_plan.hpp"
#include "sim_series.hpp"

namespace hilt::estimation {
namespace {

constexpr double kWithin =
    0.25;  // the bar of docs/estimation.md: predicted within 25 % of achieved

int seeds() {
  const char* env = std::getenv("HILT_ACCURACY_SEEDS");
  const int n = env ? std::atoi(env) : 2;
  return n > 0 ? n : 2;
}

SchemeGeometry blocks_geometry() {
  SchemeGeometry g;
  g.inner_rates_dps = {1, 6, 12};
  g.cycles = 1;
  g.rest_s = 10;
  g.tail_s = 10;
  return g;
}

// The same capture on the simulator: `blocks` rounds over the rates, one cycle each.
sim::CaptureProgram program(int blocks) {
  sim::CaptureProgram p;
  p.inner_rates_dps.clear();
  for (int b = 0; b < blocks; ++b)
    for (double r : blocks_geometry().inner_rates_dps) p.inner_rates_dps.push_back(r);
  p.cycles = 1;
  p.rest_before_s = 10;
  p.gap_s = 10;
  p.rest_after_s = 10;
  return p;
}

// Reported standard errors within 25 % of the prediction for every seed, and the scatter of the
// estimates about the truth consistent with the predicted standard error (the sum of the squared
// errors in predicted sigmas within the chi^2 distribution's 0.05 % .. 99.95 % quantiles).
void check_grade(double grade) {
  SCOPED_TRACE(::testing::Message() << "grade x" << grade);
  UnitNoise noise;
  noise.gyro_arw_dpsh *= grade;
  noise.accel_vrw_ug_rhz *= grade;
  const std::vector<PrecisionPrediction> predicted = predict_blocks(blocks_geometry(), 4, noise);
  ASSERT_EQ(predicted.size(), 4u);
  for (int blocks : {1, 4}) {
    SCOPED_TRACE(::testing::Message() << blocks << " blocks");
    const PrecisionPrediction& p = predicted[static_cast<std::size_t>(blocks - 1)];
    ASSERT_TRUE(p.dt_ge_stderr_s && p.dt_ga_stderr_s && p.hysteresis_stderr_deg);
    double ge_chi2 = 0, ga_chi2 = 0;
    for (int s = 1; s <= seeds(); ++s) {
      SCOPED_TRACE(::testing::Message() << "seed " << s);
      sim::WorldConfig c;
      c.seed = 1000 + static_cast<std::uint64_t>(s);
      c.encoder_delay_s = 3.5e-4;
      c.accel_delay_s = 5.2e-4;
      c.imu.gyro_arw_dpsh = noise.gyro_arw_dpsh;
      c.imu.accel_vrw_ug_rhz = noise.accel_vrw_ug_rhz;
      const AnalysisResult r = analyze_series(simulate(c, program(blocks)));
      ASSERT_TRUE(r.gyro_encoder && r.gyro_accel);
      EXPECT_NEAR(r.gyro_encoder->stderr_s / *p.dt_ge_stderr_s, 1.0, kWithin);
      EXPECT_NEAR(r.gyro_accel->stderr_s / *p.dt_ga_stderr_s, 1.0, kWithin);
      EXPECT_NEAR(r.gyro_encoder->hysteresis_stderr_deg / *p.hysteresis_stderr_deg, 1.0, kWithin);
      EXPECT_EQ(static_cast<int>(r.gyro_encoder->events.size()), p.inner_events);
      EXPECT_EQ(static_cast<int>(r.gyro_accel->flips.size()), p.flips);
      ge_chi2 += std::pow((r.gyro_encoder->delay_s - c.encoder_delay_s) / *p.dt_ge_stderr_s, 2);
      ga_chi2 += std::pow((r.gyro_accel->delay_s - c.accel_delay_s) / *p.dt_ga_stderr_s, 2);
    }
    const boost::math::chi_squared chi2(seeds());
    EXPECT_GT(ge_chi2, boost::math::quantile(chi2, 5e-4));
    EXPECT_LT(ge_chi2, boost::math::quantile(chi2, 1 - 5e-4));
    EXPECT_GT(ga_chi2, boost::math::quantile(chi2, 5e-4));
    EXPECT_LT(ga_chi2, boost::math::quantile(chi2, 1 - 5e-4));
  }
}

TEST(PrecisionPlanOnSim, IcdGrade) { check_grade(1.0); }
TEST(PrecisionPlanOnSim, ThreeTimesTheRandomWalks) { check_grade(3.0); }
TEST(PrecisionPlanOnSim, TenTimesTheRandomWalks) { check_grade(10.0); }

}  // namespace
}  // namespace hilt::estimation
