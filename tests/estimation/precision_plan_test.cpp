// The precision plan on a scheme's geometry: how the predicted standard errors follow
// the blocks, the noise and the rates; the shortcut over blocks against a full analysis.
#include "estimation/precision_plan.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"

namespace hilt::estimation {
namespace {

SchemeGeometry acceptance_block() {
  SchemeGeometry g;
  g.inner_rates_dps = {1, 6, 12};
  g.cycles = 1;
  g.rest_s = 10;
  g.tail_s = 10;
  return g;
}

TEST(SchemeGeometry, DurationIsTheMovesAndRests) {
  SchemeGeometry g;
  g.inner_rates_dps = {6};
  g.cycles = 2;
  g.rest_s = 10;
  g.tail_s = 1;
  // inner 360 deg at 6 deg/s, 50 deg/s^2: 60 + 0.12 s; outer 180 deg at 30 deg/s, 100 deg/s^2: 6.3
  // s
  EXPECT_NEAR(g.block_duration_s(), 10 + 8 * 60.12 + 2 * 6.3, 1e-9);
  g.blocks = 3;
  EXPECT_NEAR(g.duration_s(), 3 * g.block_duration_s() + 1, 1e-9);
  const GeometrySeries s = geometry_series(std::span(&g, 1));
  ASSERT_EQ(s.block_start_s.size(), 3u);
  EXPECT_NEAR(s.block_start_s[1], g.block_duration_s(), 1e-9);
  g.cycles = 0;
  EXPECT_THROW(geometry_series(std::span(&g, 1)), InputError);
}

TEST(PrecisionPlan, BlocksShortcutEqualsTheFullAnalysis) {
  const UnitNoise noise;
  const std::vector<PrecisionPrediction> by_blocks = predict_blocks(acceptance_block(), 4, noise);
  ASSERT_EQ(by_blocks.size(), 4u);
  // Equal up to where the encoder quantisation falls on the repeated block's moves (< 0.1 %).
  for (int k : {1, 2, 4}) {
    SCOPED_TRACE(k);
    SchemeGeometry g = acceptance_block();
    g.blocks = k;
    const PrecisionPrediction full = predict_precision(g, noise);
    const PrecisionPrediction& p = by_blocks[static_cast<std::size_t>(k - 1)];
    EXPECT_EQ(p.blocks, k);
    EXPECT_EQ(p.inner_events, full.inner_events);
    EXPECT_EQ(p.flips, full.flips);
    EXPECT_NEAR(p.rig_time_s, full.rig_time_s, 1e-9);
    EXPECT_NEAR(*p.dt_ge_stderr_s / *full.dt_ge_stderr_s, 1.0, 1e-3);
    EXPECT_NEAR(*p.dt_ga_stderr_s / *full.dt_ga_stderr_s, 1.0, 1e-3);
    EXPECT_NEAR(*p.hysteresis_stderr_deg / *full.hysteresis_stderr_deg, 1.0, 1e-3);
    EXPECT_NEAR(*p.min_nonlinearity_s / *full.min_nonlinearity_s, 1.0, 1e-3);
  }
}

TEST(PrecisionPlan, MoreBlocksAndLessNoiseGiveSmallerStandardErrors) {
  UnitNoise noise;
  const std::vector<PrecisionPrediction> p = predict_blocks(acceptance_block(), 4, noise);
  EXPECT_EQ(p[0].inner_events, 18);  // 3 rates x 2 inner runs x 3 transitions
  EXPECT_EQ(p[0].flips, 6);
  EXPECT_EQ(p[3].inner_events, 72);
  for (std::size_t k = 1; k < p.size(); ++k) {
    EXPECT_LT(*p[k].dt_ge_stderr_s, *p[k - 1].dt_ge_stderr_s);
    EXPECT_LT(*p[k].dt_ga_stderr_s, *p[k - 1].dt_ga_stderr_s);
    EXPECT_LT(*p[k].min_nonlinearity_s, *p[k - 1].min_nonlinearity_s);
  }
  // The flips' velocity noise alone sets dt_ga: 1/sqrt(blocks).
  EXPECT_NEAR(*p[3].dt_ga_stderr_s / *p[0].dt_ga_stderr_s, 0.5, 0.01);
  // The ICD grade: about 0.15 us and 2 us after one block.
  EXPECT_NEAR(*p[0].dt_ge_stderr_s, 0.15e-6, 0.05e-6);
  EXPECT_NEAR(*p[0].dt_ga_stderr_s, 2e-6, 0.3e-6);
  UnitNoise noisy = noise;
  noisy.accel_vrw_ug_rhz *= 10;
  noisy.gyro_arw_dpsh *= 10;
  const PrecisionPrediction q = predict_blocks(acceptance_block(), 1, noisy)[0];
  EXPECT_NEAR(*q.dt_ga_stderr_s / *p[0].dt_ga_stderr_s, 10.0, 0.1);
  // The heading noise dominates dt_ge, the encoder quantisation is the rest: less than 10x.
  EXPECT_GT(*q.dt_ge_stderr_s / *p[0].dt_ge_stderr_s, 5.0);
  EXPECT_LT(*q.dt_ge_stderr_s / *p[0].dt_ge_stderr_s, 10.0);
}

TEST(PrecisionPlan, OneRateHasNoLinearityCheckAndBadNoiseIsAnInputError) {
  SchemeGeometry g = acceptance_block();
  g.inner_rates_dps = {6};
  const PrecisionPrediction p = predict_precision(g, UnitNoise{});
  EXPECT_TRUE(p.dt_ge_stderr_s);
  EXPECT_FALSE(p.min_nonlinearity_s);
  UnitNoise bad;
  bad.gyro_arw_dpsh = 0;
  EXPECT_THROW(predict_precision(g, bad), InputError);
  EXPECT_THROW(predict_blocks(g, 0, UnitNoise{}), InputError);
}

}  // namespace
}  // namespace hilt::estimation
