#include "harness/report/report_capture.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "estimation/analysis.hpp"
#include "report_test_support.hpp"
#include "tests/support/reference_samples.hpp"

namespace hilt::report {
namespace {

namespace fs = std::filesystem;
using test_support::SyntheticScheme;

constexpr double kFrameS = 0.005;
constexpr double kStairSigmas = 3;  // the estimator's turn-round stairs against the synthetic truth
constexpr double kRateTol = 0.01;   // relative: plateau rates of the synthetic scheme
constexpr double kFlipAngleTolDeg = 0.1;

fs::path capture_file(const std::string& name, const SyntheticScheme& scheme) {
  const fs::path dir = fs::path(HILT_BINARY_DIR) / "test-output" / "report_capture_test";
  fs::create_directories(dir);
  const fs::path path = dir / name;
  test_support::write_synthetic_capture(path, scheme);
  return path;
}

TEST(LoadReportCapture, OneParseGivesTheSeriesTheSegmentationAndTheEstimatorsResult) {
  const fs::path path = capture_file("one-parse.rins", {});
  const ReportCapture c = load_report_capture(path, "one-parse.rins");
  EXPECT_EQ(c.name, "one-parse.rins");
  EXPECT_EQ(c.series().frames.crc_errors, 0u);
  EXPECT_EQ(c.series().points.size(), c.series().frames.nav);
  EXPECT_EQ(c.series().encoders.inner_deg.size(), c.series().points.size());
  EXPECT_EQ(c.analysis.segmentation.outer_moves.size(), 4u);
  // The same numbers as `hilt analyze` (estimation::analyze_capture) on the same file.
  const estimation::AnalysisResult direct = estimation::analyze_capture(path);
  ASSERT_TRUE(c.result().gyro_encoder && direct.gyro_encoder);
  EXPECT_EQ(c.result().gyro_encoder->delay_s, direct.gyro_encoder->delay_s);
  EXPECT_EQ(c.result().gyro_encoder->events.size(), direct.gyro_encoder->events.size());
  ASSERT_TRUE(c.result().gyro_accel && direct.gyro_accel);
  EXPECT_EQ(c.result().gyro_accel->delay_s, direct.gyro_accel->delay_s);
}

TEST(EstimatedTurnRounds, OnePerInnerCycleWithTheSyntheticStair) {
  SyntheticScheme scheme;
  scheme.dt_ge_s = 2e-4;
  const ReportCapture c = load_report_capture(capture_file("turn-rounds.rins", scheme), "c");
  const auto turn_rounds = estimated_turn_rounds(c);
  ASSERT_EQ(turn_rounds.size(), 4u);  // one per inner cycle; the starts and stops are not drawn
  for (const estimation::InnerEvent* e : turn_rounds) {
    EXPECT_EQ(e->kind, "turn_round");
    EXPECT_EQ(e->dir_after, -e->dir_before);
    EXPECT_NEAR(e->stair_deg, 2 * e->rate_dps * 2e-4, kStairSigmas * e->stair_stderr_deg)
        << e->time_s;
  }
  EXPECT_NEAR(turn_rounds[0]->rate_dps, 6.0, 6 * kRateTol);
  EXPECT_NEAR(turn_rounds[3]->rate_dps, 12.0, 12 * kRateTol);
  EXPECT_TRUE(raw_turn_rounds(c).empty());  // drawn from the estimate only
  EXPECT_EQ(plotted_turn_rounds(c), 4u);
  EXPECT_EQ(plotted_flips(c), 4u);
}

TEST(RawTurnRounds, WithoutAnEstimateTheSegmentationsOwnEventsAreDrawn) {
  const ReportCapture c = load_report_capture(
      capture_file("unestimable.rins", test_support::unestimable_scheme()), "c");
  ASSERT_FALSE(c.result().gyro_encoder);
  EXPECT_EQ(c.result().gyro_encoder_reason, "no inner transition between constant-rate plateaus");
  ASSERT_FALSE(c.result().gyro_accel);
  EXPECT_EQ(c.result().gyro_accel_reason, "no outer flip with enough data before and after it");

  const std::vector<RawTurnRound> raw = raw_turn_rounds(c);
  ASSERT_EQ(raw.size(), 4u);  // 2 cycles at 6 °/s, 2 at 12 °/s
  for (std::size_t i = 0; i < raw.size(); ++i) {
    // The 4° passes at 12 °/s never reach their rate: the segmentation's median rate is lower.
    if (i < 2) {
      EXPECT_NEAR(raw[i].rate_dps, 6.0, 6.0 * kRateTol) << i;
    } else {
      EXPECT_THAT(raw[i].rate_dps, ::testing::AllOf(::testing::Gt(10.0), ::testing::Lt(12.0)));
    }
    EXPECT_EQ(raw[i].transition->kind, estimation::TransitionKind::kTurnRound);
    // φ_out 0 then 180: the normaliser keeps every stair positive.
    const double cos_outer = std::cos(raw[i].outer_deg * std::acos(-1.0) / 180.0);
    EXPECT_NEAR(std::abs(cos_outer), 1.0, 1e-9);
    EXPECT_DOUBLE_EQ(raw[i].normaliser, 2.0 / (cos_outer * (raw[i].transition->dir_after -
                                                            raw[i].transition->dir_before)));
  }
  const std::vector<std::size_t> flips = raw_flips(c);
  ASSERT_EQ(flips.size(), 4u);
  const auto& moves = c.analysis.segmentation.outer_moves;
  EXPECT_NEAR(moves[flips[0]].angle_deg, 180.0, kFlipAngleTolDeg);
  EXPECT_NEAR(moves[flips[1]].angle_deg, -180.0, kFlipAngleTolDeg);
  EXPECT_EQ(plotted_turn_rounds(c), 4u);
  EXPECT_EQ(plotted_flips(c), 4u);
}

TEST(AnalyseForReport, NoFramesMeansNoEstimatesWithTheReason) {
  const ReportCapture c = analyse_for_report({}, "empty.rins");
  EXPECT_FALSE(c.result().gyro_encoder);
  EXPECT_FALSE(c.result().gyro_accel);
  EXPECT_EQ(c.result().gyro_encoder_reason, kNoFramesReason);
  EXPECT_EQ(c.result().gyro_accel_reason, kNoFramesReason);
  EXPECT_EQ(plotted_turn_rounds(c), 0u);
  EXPECT_EQ(plotted_flips(c), 0u);
}

TEST(CombinedGyroEncoder, OwnResultForOneCaptureCrossRateFitForSeveral) {
  constexpr double kDtGeS = 3.5e-4;
  // On this synthetic capture the estimator's start and stop stairs come out 2-4 % low (its
  // turn-round stairs are within 0.02 %), which puts dt_ge a few µs below the truth.
  constexpr double kDelayTolS = 5e-6;
  SyntheticScheme six, twelve;
  six.rates_dps = {6.0};
  twelve.rates_dps = {12.0};
  std::vector<ReportCapture> captures;
  captures.push_back(load_report_capture(capture_file("six.rins", six), "six.rins"));
  const auto one = combined_gyro_encoder(captures);
  ASSERT_TRUE(one);
  EXPECT_EQ(one->delay_s, captures[0].result().gyro_encoder->delay_s);

  captures.push_back(load_report_capture(capture_file("twelve.rins", twelve), "twelve.rins"));
  const auto both = combined_gyro_encoder(captures);
  ASSERT_TRUE(both);
  EXPECT_EQ(both->events.size(), captures[0].result().gyro_encoder->events.size() +
                                     captures[1].result().gyro_encoder->events.size());
  ASSERT_EQ(both->rates.size(), 2u);
  // Each rate's stair is the weighted mean of that rate's events: the capture's own figure.
  for (std::size_t i = 0; i < 2; ++i) {
    const estimation::RateStair& own = captures[i].result().gyro_encoder->rates.at(0);
    EXPECT_NEAR(both->rates[i].rate_dps, own.rate_dps, 1e-12) << i;
    EXPECT_NEAR(both->rates[i].stair_deg, own.stair_deg, 1e-12) << i;
    EXPECT_NEAR(both->rates[i].stderr_deg, own.stderr_deg, 1e-12) << i;
  }
  EXPECT_NEAR(both->delay_s, kDtGeS, kDelayTolS);
  EXPECT_NE(both->delay_s, captures[0].result().gyro_encoder->delay_s);  // a fit of its own
  EXPECT_TRUE(both->hysteresis_estimated);  // two rates separate h from dt_ge

  EXPECT_FALSE(combined_gyro_encoder({analyse_for_report({}, "empty")}));
}

// Sample truth (ideal-paper-1-6-12-steps1-2.json): dt_ge 3.5e-4 s, dt_ga 5.2e-4 s; reversals at
// 370.02, 801.46 and 903.12 s with φ_out 0, 180, 360 degrees; three +180° flips.
TEST(LoadReportCapture, PaperSampleDrawsTheTruthsTurnRoundsAndFlips) {
  constexpr double kEventTimeTolS = 0.05;
  constexpr double kIdealRelTol = 0.02;  // ideal data: the estimator's steps within 2 %
  const fs::path path = hilt::testing::reference_sample("ideal-paper-1-6-12-steps1-2.rins");
  const ReportCapture c = load_report_capture(path, "paper");
  EXPECT_EQ(c.series().frames.nav, 189932u);
  const auto turn_rounds = estimated_turn_rounds(c);
  ASSERT_EQ(turn_rounds.size(), 3u);
  const double times[] = {370.02, 801.46, 903.12};
  const double rates[] = {1.0, 6.0, 12.0};
  const double steps[] = {-0.0007, 0.0042, -0.0084};  // expected_dheading_deg of the truth
  for (int i = 0; i < 3; ++i) {
    const estimation::InnerEvent& e = *turn_rounds[i];
    // Frame j carries the state at (j+1)T: the counter's time is one frame early.
    EXPECT_NEAR(e.time_s + kFrameS, times[i], kEventTimeTolS) << i;
    EXPECT_NEAR(e.rate_dps, rates[i], kRateTol * rates[i]) << i;
    EXPECT_NEAR(e.step_deg, steps[i], kIdealRelTol * std::abs(steps[i])) << i;
  }
  ASSERT_TRUE(c.result().gyro_accel);
  const auto& flips = c.result().gyro_accel->flips;
  ASSERT_EQ(flips.size(), 3u);
  for (const estimation::FlipEvent& f : flips) {
    EXPECT_NEAR(f.angle_deg, 180.0, kFlipAngleTolDeg);
    EXPECT_NEAR(f.stair_mps / f.gain_mps_per_s, 5.2e-4, kIdealRelTol * 5.2e-4) << f.mid_s;
  }
}

TEST(HeadingChange, TakesTheShorterWayRoundNorth) {
  EXPECT_NEAR(heading_change_deg(0.001, 359.999), 0.002, 1e-9);
  EXPECT_NEAR(heading_change_deg(359.999, 0.001), -0.002, 1e-9);
  EXPECT_DOUBLE_EQ(heading_change_deg(180.0, 0.0), -180.0);  // [-180, 180): core/angles.hpp
  EXPECT_DOUBLE_EQ(heading_change_deg(0.0, 180.0), -180.0);
  EXPECT_DOUBLE_EQ(line_at({0, 10, 2.0, -0.5}, 4.0, 6.0), 1.0);
}

TEST(Binned, BinMeansOverTheWindowRelativeToTheReferenceTime) {
  std::vector<estimation::NavPoint> points(1000);
  for (std::size_t i = 0; i < points.size(); ++i) {
    points[i].time_s = static_cast<double>(i) * kFrameS;
    points[i].heading_deg = 2.0 * points[i].time_s;
  }
  const auto value = [](const estimation::NavPoint& p) { return p.heading_deg; };
  // [1, 2.0025] s in bins of 0.10025 s: 21 samples each (1.000 .. 1.100, 1.105 .. 1.205, ...),
  // the tenth holds the 12 samples from 1.945 to 2.000 s.
  const std::vector<PlotPoint> out = binned(points, 1.0, 2.0025, 1.5, 1e3, 10, value);
  ASSERT_EQ(out.size(), 10u);
  EXPECT_NEAR(out[0].x, 1.05 - 1.5, 1e-9);
  EXPECT_NEAR(out[0].y, 2.0 * 1.05 * 1e3, 1e-6);
  EXPECT_NEAR(out.back().x, 1.9725 - 1.5, 1e-9);
  EXPECT_TRUE(binned(points, 10.0, 11.0, 0, 1, 10, value).empty());  // outside the data
}

}  // namespace
}  // namespace hilt::report
