#include "harness/report/report_plots.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "estimation/gravity.hpp"
#include "harness/report/report_text.hpp"
#include "report_test_support.hpp"

namespace hilt::report {
namespace {

namespace fs = std::filesystem;
using test_support::SyntheticScheme;
using ::testing::HasSubstr;

// The estimator's lines are 2 s local levels with its joint model's slope; on a noise-free capture
// the data stays within a few encoder LSB of them (1 LSB = 5.4e-3 mdeg).
constexpr double kDataTolMdeg = 0.05;
constexpr double kStepTolMdeg = 5e-3;   // the lines' step at the turn-round against its stair
constexpr double kRawRefTolMdeg = 0.1;  // raw data: relative to the apex, not quite at zero rate
constexpr double kFlipTolMmps = 0.01;
constexpr double kFlipDurationS = 180.0 / 30.0 + 30.0 / 100.0;  // 180° at 30 °/s, 100 °/s² ramps

ReportCapture capture(const std::string& name, const SyntheticScheme& scheme) {
  const fs::path dir = fs::path(HILT_BINARY_DIR) / "test-output" / "report_plots_test";
  fs::create_directories(dir);
  test_support::write_synthetic_capture(dir / name, scheme);
  return load_report_capture(dir / name, name);
}

// The paper's delays at 6 and 12 °/s, estimated (one capture, shared by the tests).
const std::vector<ReportCapture>& estimated() {
  static const std::vector<ReportCapture> captures{capture("estimated.rins", {})};
  return captures;
}

const std::vector<ReportCapture>& unestimable() {
  static const std::vector<ReportCapture> captures{
      capture("unestimable.rins", test_support::unestimable_scheme())};
  return captures;
}

TEST(TurnRoundPlots, OnePlotPerEstimatorRateWithItsStairInTheNote) {
  const estimation::GyroEncoderResult& ge = *estimated()[0].result().gyro_encoder;
  const auto turn_rounds = estimated_turn_rounds(estimated()[0]);  // in time order: 6, then 12
  std::size_t event = 0;
  const std::vector<Plot> plots = turn_round_plots(estimated(), ge);
  const std::vector<estimation::RateStair> rates = turn_round_stairs(ge);
  ASSERT_EQ(rates.size(), 2u);
  ASSERT_EQ(plots.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const Plot& p = plots[i];
    const double rate = i == 0 ? 6.0 : 12.0;
    EXPECT_THAT(p.title, HasSubstr(i == 0 ? "6.0 °/s" : "12.0 °/s"));
    ASSERT_EQ(p.series.size(), 3u * 2);  // per turn-round: data, fit before, fit after
    EXPECT_EQ(rates[i].turnrounds, 2);
    // The note is the estimator's per-rate stair, to the digit.
    EXPECT_THAT(p.note, HasSubstr("stair " + fixed(rates[i].stair_deg * 1e3, 4) + " ± " +
                                  fixed(rates[i].stderr_deg * 1e3, 4) + " mdeg (2 turn-rounds)"));
    const double stair_mdeg = 2 * rate * 3.5e-4 * 1e3;  // 4.2 and 8.4 mdeg
    for (std::size_t k = 0; k < p.series.size(); k += 3) {
      const PlotSeries& data = p.series[k];
      EXPECT_EQ(data.style, SeriesStyle::points);
      EXPECT_GT(data.points.size(), 100u);
      EXPECT_LE(data.points.size(), 300u + 1);
      EXPECT_NEAR(data.points.front().y, 0.0, kDataTolMdeg);
      EXPECT_NEAR(data.points.back().y, stair_mdeg, kDataTolMdeg);  // normalised: positive
      EXPECT_LT(data.points.front().x, -2.0);                       // the estimator's 2 s lines
      EXPECT_GT(data.points.back().x, 2.0);
      const PlotSeries& after = p.series[k + 2];
      EXPECT_EQ(after.style, SeriesStyle::dashed_line);
      EXPECT_DOUBLE_EQ(after.points.front().x, 0.0);  // extrapolated to the turn-round
      EXPECT_NEAR(after.points.front().y, turn_rounds.at(event)->stair_deg * 1e3, kStepTolMdeg);
      ++event;
    }
    ASSERT_EQ(p.bands.size(), 1u);
    EXPECT_LT(p.bands[0].x0, 0);
    EXPECT_GT(p.bands[0].x1, 0);
  }
}

TEST(StairRatePlot, PointsErrorBarsAndLineAreTheEstimators) {
  const estimation::GyroEncoderResult& ge = *estimated()[0].result().gyro_encoder;
  const Plot p = stair_rate_plot(&ge, "estimation library");
  ASSERT_EQ(p.series.size(), 2u);
  const PlotSeries& points = p.series[0];
  EXPECT_EQ(points.style, SeriesStyle::error_bars);
  const std::vector<estimation::RateStair> rates = turn_round_stairs(ge);
  ASSERT_EQ(points.points.size(), rates.size());
  ASSERT_EQ(points.y_err.size(), rates.size());
  for (std::size_t i = 0; i < rates.size(); ++i) {
    EXPECT_DOUBLE_EQ(points.points[i].x, rates[i].rate_dps);
    EXPECT_DOUBLE_EQ(points.points[i].y, rates[i].stair_deg * 1e3);
    EXPECT_DOUBLE_EQ(points.y_err[i], rates[i].stderr_deg * 1e3);
  }
  const PlotSeries& line = p.series[1];
  EXPECT_THAT(line.label, HasSubstr("(estimation library)"));
  EXPECT_DOUBLE_EQ(line.points[0].y, ge.hysteresis_deg * 1e3);
  const double slope = (line.points[1].y - line.points[0].y) / line.points[1].x;
  EXPECT_NEAR(slope, 2 * ge.delay_s * 1e3, 1e-12);
  EXPECT_THAT(p.note, HasSubstr("dt_ge = " + fixed(ge.delay_s * 1e6, 2) + " ± " +
                                fixed(ge.stderr_s * 1e6, 2) + " µs"));
}

TEST(StairRatePlot, WithoutAnEstimateItIsEmptyAndSaysSo) {
  const Plot p = stair_rate_plot(nullptr, "estimation library");
  ASSERT_EQ(p.series.size(), 1u);
  EXPECT_TRUE(p.series[0].points.empty());
  EXPECT_THAT(p.note, HasSubstr("no gyro-encoder estimate"));
  EXPECT_THAT(render_svg(p), HasSubstr("no data"));
}

TEST(FlipPlots, TheEstimatorsFlipsWithTheVelocityStepAndDtGa) {
  const ReportCapture& c = estimated()[0];
  const std::vector<Plot> plots = flip_plots(c);
  const auto& flips = c.result().gyro_accel->flips;
  ASSERT_EQ(plots.size(), 4u);
  ASSERT_EQ(flips.size(), 4u);
  const double dv_mmps = estimation::wgs84_gravity_mps2(40, 0) * 5.2e-4 * std::numbers::pi * 1e3;
  for (std::size_t i = 0; i < plots.size(); ++i) {
    const Plot& p = plots[i];
    const double sign = i % 2 == 0 ? 1 : -1;  // +180 then -180 at each rate
    EXPECT_THAT(p.title, HasSubstr(i % 2 == 0 ? "Flip +180° at 30 °/s" : "Flip -180° at 30 °/s"));
    ASSERT_EQ(p.series.size(), 3u);  // data, fit before, fit after
    EXPECT_GT(p.series[0].points.size(), 100u);
    EXPECT_NEAR(p.series[0].points.front().y, 0.0, kFlipTolMmps);
    EXPECT_NEAR(p.series[0].points.back().y, sign * dv_mmps, kFlipTolMmps);
    EXPECT_NEAR(p.bands[0].x1 - p.bands[0].x0, kFlipDurationS, 0.05);
    const double dt_ga_us = flips[i].stair_mps / flips[i].gain_mps_per_s * 1e6;
    EXPECT_NEAR(dt_ga_us, 520.0, 1.0);
    EXPECT_THAT(p.note, HasSubstr("Δv " + fixed(flips[i].stair_mps * 1e3, 3) + " mm/s → dt_ga " +
                                  fixed(dt_ga_us, 1) + " µs"));
  }
}

TEST(RawPlots, WithoutAnEstimateTheRawDataAroundTheSegmentationsEvents) {
  const ReportCapture& c = unestimable()[0];
  ASSERT_FALSE(c.result().gyro_encoder);
  const std::vector<Plot> turn_rounds = raw_turn_round_plots(c);
  ASSERT_EQ(turn_rounds.size(), 2u);  // 6 and 12 °/s, two turn-rounds each
  EXPECT_THAT(turn_rounds[0].title, HasSubstr("6.0 °/s (no estimate)"));
  // The 4° passes at 12 °/s never reach their rate: the segmentation's median rate is lower.
  EXPECT_THAT(turn_rounds[1].title, HasSubstr("°/s (no estimate)"));
  for (std::size_t i = 0; i < turn_rounds.size(); ++i) {
    const Plot& p = turn_rounds[i];
    const double half_stair_mdeg = (i == 0 ? 6.0 : 12.0) * 3.5e-4 * 1e3;  // ω·dt_ge at cruise
    ASSERT_EQ(p.series.size(), 2u);                                       // data only, no fits
    for (const PlotSeries& s : p.series) {
      EXPECT_EQ(s.style, SeriesStyle::points);
      EXPECT_GT(s.points.size(), 100u);
      // From rest before the run (0), through both passes, to the stop before the flip.
      EXPECT_NEAR(s.points.front().y, 0.0, kRawRefTolMdeg);
      // Relative to the apex and normalised: -ω·dt_ge in the pass before, +ω·dt_ge after.
      double lo = 0, hi = 0;
      for (const PlotPoint& q : s.points) {
        lo = std::min(lo, q.y);
        hi = std::max(hi, q.y);
      }
      EXPECT_NEAR(lo, -half_stair_mdeg, 0.1 * half_stair_mdeg);
      EXPECT_NEAR(hi, half_stair_mdeg, 0.1 * half_stair_mdeg);
    }
    EXPECT_THAT(p.note, HasSubstr("no estimate"));
  }
  const std::vector<Plot> flips = flip_plots(c);
  ASSERT_EQ(flips.size(), 4u);
  const double dv_mmps = estimation::wgs84_gravity_mps2(40, 0) * 5.2e-4 * std::numbers::pi * 1e3;
  for (std::size_t i = 0; i < flips.size(); ++i) {
    const Plot& p = flips[i];
    EXPECT_THAT(p.title, HasSubstr("(no estimate)"));
    ASSERT_EQ(p.series.size(), 1u);
    EXPECT_NEAR(p.series[0].points.back().y, (i % 2 == 0 ? 1 : -1) * dv_mmps, kFlipTolMmps);
    EXPECT_NEAR(p.bands[0].x1 - p.bands[0].x0, kFlipDurationS, 0.05);
  }
}

}  // namespace
}  // namespace hilt::report
