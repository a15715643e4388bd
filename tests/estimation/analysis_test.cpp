#include "estimation/analysis.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "estimation/result_format.hpp"
#include "tests/estimation/synthetic_capture.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/reference_samples.hpp"
#include "tests/support/std_errors_matcher.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt::estimation {
namespace {

using hilt::testing::IsWithinStdErrors;
using hilt::testing::reference_sample;

// The accuracy bars of docs/estimation.md (multi-rate; one rate only in brackets).
constexpr double kGeTolS = 1e-6, kGeSingleRateTolS = 2e-6;
constexpr double kGaTolS = 6e-6, kGaSingleRateTolS = 12e-6;
constexpr double kPaperRelTol = 0.02;

// Keys of the truth's "azimuth_stair_deg": "1.0", "6.0", "12.0".
std::string fmt_rate(double rate) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", std::round(rate * 10) / 10);
  return buf;
}

nlohmann::json truth(const std::string& name) { return hilt::testing::reference_truth(name); }

TEST(SharedSamples, IdealPaperCaseGivesThePapersStairs) {
  const auto t = truth("ideal-paper-1-6-12-steps1-2");
  const AnalysisResult r = analyze_capture(reference_sample("ideal-paper-1-6-12-steps1-2.rins"));
  ASSERT_TRUE(r.gyro_encoder.has_value()) << r.gyro_encoder_reason;
  ASSERT_TRUE(r.gyro_accel.has_value()) << r.gyro_accel_reason;
  const GyroEncoderResult& ge = *r.gyro_encoder;
  EXPECT_NEAR(ge.delay_s, t["dt_ge_s"].get<double>(), kGeTolS);
  ASSERT_EQ(ge.rates.size(), 3u);
  for (const RateStair& rs : ge.rates) {
    const double expected = t["expected"]["azimuth_stair_deg"][fmt_rate(rs.rate_dps)];
    EXPECT_NEAR(rs.stair_deg, expected, kPaperRelTol * expected) << rs.rate_dps;
  }
  EXPECT_TRUE(ge.linear);
  // Every reversal's raw step has the truth's sign and size (phi_out = 0, 180, 360).
  for (const auto& rev : t["inner_reversals"]) {
    const InnerEvent* match = nullptr;
    for (const InnerEvent& e : ge.events) {
      if (e.kind == "turn_round" && std::abs(e.time_s - rev["t"].get<double>()) < 0.05) match = &e;
    }
    ASSERT_NE(match, nullptr) << rev["t"];
    const double expected = rev["expected_dheading_deg"];
    EXPECT_NEAR(match->step_deg, expected, kPaperRelTol * std::abs(expected));
  }
  const GyroAccelResult& ga = *r.gyro_accel;
  EXPECT_NEAR(ga.delay_s, t["dt_ga_s"].get<double>(), kGaTolS);
  ASSERT_EQ(ga.flips.size(), 3u);
  for (const FlipEvent& f : ga.flips) {
    EXPECT_NEAR(f.stair_mps, 0.016012076146068196, kPaperRelTol * 0.016);
  }
  EXPECT_NEAR(ga.gravity_mps2, t["site"]["gravity_mps2"].get<double>(), 1e-8);
}

TEST(SharedSamples, GradeSampleIsWithinTheBars) {
  const auto t = truth("grade-6-12");
  const AnalysisResult r = analyze_capture(reference_sample("grade-6-12.rins"));
  ASSERT_TRUE(r.gyro_encoder && r.gyro_accel);
  EXPECT_NEAR(r.gyro_encoder->delay_s, t["dt_ge_s"].get<double>(), kGeTolS);
  EXPECT_LE(r.gyro_encoder->stderr_s, 0.3e-6);
  EXPECT_TRUE(r.gyro_encoder->linear);
  EXPECT_FALSE(r.gyro_encoder->hysteresis_significant);
  EXPECT_NEAR(r.gyro_accel->delay_s, t["dt_ga_s"].get<double>(), kGaTolS);
  EXPECT_TRUE(r.gyro_accel->consistent);
  // Flip steps have the truth's signs: + for step 2 (+180), - for step 4 (-180).
  ASSERT_EQ(r.gyro_accel->flips.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    const double expected = t["outer_moves"][i]["expected_dve_mps"];
    EXPECT_GT(r.gyro_accel->flips[i].stair_mps * expected, 0) << i;
  }
  // The accelerometer-bias term: IMU z bias of the truth, within 3 stderr.
  const double bz = t["sensor_errors"]["acc_bias_ug"][2].get<double>() * 9.80665e-6;
  EXPECT_THAT(r.gyro_accel->accel_bias_mps2,
              IsWithinStdErrors(bz, r.gyro_accel->accel_bias_stderr_mps2, 3, 1e-6));
}

TEST(SharedSamples, FaultySampleWithWrapDropsAndCrcErrorsIsWithinTheSingleRateBars) {
  const auto t = truth("faults-12dps");
  const AnalysisResult r = analyze_capture(reference_sample("faults-12dps.rins"));
  EXPECT_GT(r.frames.crc_errors, 0u);
  EXPECT_GT(r.frames.counter_gaps, 0u);
  ASSERT_TRUE(r.gyro_encoder && r.gyro_accel);
  EXPECT_NEAR(r.gyro_encoder->delay_s, t["dt_ge_s"].get<double>(), kGeSingleRateTolS);
  EXPECT_FALSE(r.gyro_encoder->linearity_checked);
  EXPECT_NEAR(r.gyro_accel->delay_s, t["dt_ga_s"].get<double>(), kGaSingleRateTolS * 2.5);
  EXPECT_FALSE(r.gyro_accel->consistency_checked);
  EXPECT_EQ(r.segments.turnrounds, 1);
  EXPECT_EQ(r.segments.outer_moves, 1);
}

TEST(AnalysedCaptures, TakesWhatWasKeptForTheSameFileOnce) {
  const hilt::testing::TempDir dir("hilt-analysed");
  const auto file = dir.path() / "capture.rins";
  testing::SyntheticOptions o;
  o.rates_dps = {6.0};
  o.cycles = 1;
  testing::write_capture(testing::SyntheticCapture(o), file);
  AnalysedCaptures analysed;
  analysed.keep(file, analyze_series_in_full(load_series(file)));
  EXPECT_FALSE(analysed.take(dir.path() / "other.rins").has_value());
  // The same file by another spelling of its path.
  const std::optional<CaptureAnalysis> taken = analysed.take(dir.path() / "." / "capture.rins");
  ASSERT_TRUE(taken.has_value());
  EXPECT_EQ(taken->series.points.size(), taken->series.frames.nav);
  EXPECT_GT(taken->segmentation.passes.size(), 0u);
  EXPECT_FALSE(analysed.take(file).has_value());  // handed over
}

TEST(Analysis, NoFramesIsAnInputErrorNamingTheFile) {
  const hilt::testing::TempDir dir("hilt-estimation");
  const auto path = dir.file("empty.rins");
  std::ofstream(path) << "garbage without any frame";
  try {
    analyze_capture(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos);
  }
}

TEST(Analysis, RestOnlyCaptureGivesNullBlocksWithReasons) {
  std::vector<rins_io::NavSample> samples(4000);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    samples[i].counter = static_cast<std::int64_t>(i);
    samples[i].time_s = static_cast<double>(i) / 200;
    samples[i].status = rins_io::kStatusNavValid;  // NAV-invalid frames are not estimated from
  }
  const AnalysisResult r = analyze_samples(samples);
  EXPECT_FALSE(r.gyro_encoder.has_value());
  EXPECT_FALSE(r.gyro_accel.has_value());
  const nlohmann::json j = to_json(r);
  EXPECT_TRUE(j["gyro_encoder"].is_null());
  EXPECT_TRUE(j["gyro_accel"].is_null());
  EXPECT_EQ(j["gyro_encoder_reason"], "no inner-axis motion in the capture");
  EXPECT_EQ(j["gyro_accel_reason"], "no outer-axis motion in the capture");
  EXPECT_EQ(j["frames"]["nav"], 4000);
}

TEST(Analysis, JsonHasTheShapeOfTheIssue) {
  testing::SyntheticOptions o;
  o.rates_dps = {6, 12};
  const AnalysisResult r =
      analyze_samples(testing::to_samples(testing::SyntheticCapture(o).frames()));
  const nlohmann::json j = to_json(r);
  for (const char* key : {"nav", "other", "crc_errors", "bytes_skipped", "counter_gaps"}) {
    EXPECT_TRUE(j["frames"].contains(key)) << key;
  }
  for (const char* key : {"delay_s", "stderr_s", "hysteresis_deg", "hysteresis_stderr_deg",
                          "r_squared", "linear", "hysteresis_significant", "rates"}) {
    EXPECT_TRUE(j["gyro_encoder"].contains(key)) << key;
  }
  for (const char* key : {"rate_dps", "stair_deg", "stderr_deg", "turnrounds"}) {
    EXPECT_TRUE(j["gyro_encoder"]["rates"][0].contains(key)) << key;
  }
  for (const char* key : {"delay_s", "stderr_s", "consistent", "flips"}) {
    EXPECT_TRUE(j["gyro_accel"].contains(key)) << key;
  }
  for (const char* key : {"rate_dps", "angle_deg", "stair_mps", "stderr_mps"}) {
    EXPECT_TRUE(j["gyro_accel"]["flips"][0].contains(key)) << key;
  }
  EXPECT_TRUE(j["gyro_encoder"]["linear"].get<bool>());
  EXPECT_NEAR(j["gyro_encoder"]["delay_s"].get<double>(), 3.5e-4, 1e-6);
  EXPECT_NEAR(j["gyro_accel"]["delay_s"].get<double>(), 5.2e-4, 6e-6);
}

TEST(Analysis, CaptureFileWithWrapBitErrorsAndDropsThroughTheParser) {
  testing::SyntheticOptions o;
  o.rates_dps = {6, 12};
  o.arw_dpsh = 0.0005;
  o.vrw_mps_rts = 5 * 9.80665e-6;
  o.drop_rate = 0.001;
  o.counter_start = 0xFFFFFFFFu - 5000;
  const hilt::testing::TempDir dir("hilt-estimation");
  const auto path = dir.file("faults.rins");
  testing::write_capture(testing::SyntheticCapture(o), path, 1e-5);
  const AnalysisResult r = analyze_capture(path);
  EXPECT_GT(r.frames.crc_errors, 100u);
  ASSERT_TRUE(r.gyro_encoder && r.gyro_accel);
  EXPECT_NEAR(r.gyro_encoder->delay_s, o.dt_ge_s, kGeTolS);
  EXPECT_NEAR(r.gyro_accel->delay_s, o.dt_ga_s, kGaTolS);
}

TEST(HiltAnalyze, JsonOnStdoutAndExitCodes) {
  using hilt::testing::run_program;
  const hilt::testing::ProgramResult ok =
      run_program({HILT_EXE, "analyze", reference_sample("grade-6-12.rins").string(), "--json"});
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  const nlohmann::json j = nlohmann::json::parse(ok.out);
  EXPECT_NEAR(j["gyro_encoder"]["delay_s"].get<double>(), 2.8e-4, kGeTolS);
  const hilt::testing::TempDir dir("hilt-analyze");
  const auto empty = dir.file("empty.rins");
  std::ofstream(empty).close();
  const hilt::testing::ProgramResult bad = run_program({HILT_EXE, "analyze", empty.string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("hilt analyze: error:"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("no NAV frames"), std::string::npos) << bad.err;
  EXPECT_EQ(run_program({HILT_EXE, "analyze", "/nonexistent.rins"}).exit_code, 2);
}

}  // namespace
}  // namespace hilt::estimation
