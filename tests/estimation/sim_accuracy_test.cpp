// The accuracy bars of docs/estimation.md on the simulator (hilt::sim): captures made in-process
// through the same byte path (codec, stream parser) and analysed with nothing but the NAV data.
// Seeds per scenario: HILT_ACCURACY_SEEDS (default 3; the bars are stated for 20:
// `HILT_ACCURACY_SEEDS=20 ctest -L accuracy`).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <random>

#include "estimation/analysis.hpp"
#include "estimation/segmentation.hpp"
#include "sim_series.hpp"
#include "tests/support/std_errors_matcher.hpp"

namespace hilt::estimation {
namespace {

using hilt::testing::IsWithinStdErrors;

constexpr double kGeTolS = 1e-6, kGaTolS = 6e-6;  // multi-rate bars
constexpr double kGeMaxStderrS = 0.3e-6, kGaMaxStderrS = 2.5e-6;
constexpr double kGeSingleRateTolS = 2e-6, kGaSingleRateTolS = 12e-6;
constexpr double kHysteresisTolDeg = 2e-5;
constexpr double kPaperRelTol = 0.02;

int seeds() {
  const char* env = std::getenv("HILT_ACCURACY_SEEDS");
  const int n = env ? std::atoi(env) : 3;
  return n > 0 ? n : 3;
}

sim::CaptureProgram multi_rate() {
  sim::CaptureProgram p;
  p.inner_rates_dps = {1, 6, 12};
  p.cycles = 1;
  return p;
}

// dt_ge and dt_ga drawn within +-2 ms from the seed.
sim::WorldConfig grade(std::uint64_t seed) {
  sim::WorldConfig c;
  c.seed = seed;
  std::mt19937_64 rng(seed * 7919 + 13);
  std::uniform_real_distribution<double> delay(-2e-3, 2e-3);
  c.encoder_delay_s = delay(rng);
  c.accel_delay_s = delay(rng);
  return c;
}

struct Tally {
  int runs = 0, ge_within_3sigma = 0, ga_within_3sigma = 0;
};

AnalysisResult check_multi_rate(const sim::WorldConfig& c, Tally& tally,
                                const sim::CaptureProgram& program = multi_rate()) {
  const AnalysisResult r = analyze_series(simulate(c, program));
  EXPECT_TRUE(r.gyro_encoder.has_value()) << r.gyro_encoder_reason;
  EXPECT_TRUE(r.gyro_accel.has_value()) << r.gyro_accel_reason;
  if (!r.gyro_encoder || !r.gyro_accel) return r;
  const double e_ge = r.gyro_encoder->delay_s - c.encoder_delay_s;
  const double e_ga = r.gyro_accel->delay_s - c.accel_delay_s;
  EXPECT_LE(std::abs(e_ge), kGeTolS) << "seed " << c.seed << " dt_ge " << c.encoder_delay_s;
  EXPECT_LE(std::abs(e_ga), kGaTolS) << "seed " << c.seed << " dt_ga " << c.accel_delay_s;
  EXPECT_LE(r.gyro_encoder->stderr_s, kGeMaxStderrS) << "seed " << c.seed;
  EXPECT_LE(r.gyro_accel->stderr_s, kGaMaxStderrS) << "seed " << c.seed;
  ++tally.runs;
  tally.ge_within_3sigma += ::testing::Value(
      r.gyro_encoder->delay_s, IsWithinStdErrors(c.encoder_delay_s, r.gyro_encoder->stderr_s, 3));
  tally.ga_within_3sigma += ::testing::Value(
      r.gyro_accel->delay_s, IsWithinStdErrors(c.accel_delay_s, r.gyro_accel->stderr_s, 3));
  std::printf(
      "seed %3llu  dt_ge err %+7.3f us (stderr %.3f)  dt_ga err %+7.3f us (stderr %.3f)"
      "  h %+.2e (%.1e)\n",
      static_cast<unsigned long long>(c.seed), e_ge * 1e6, r.gyro_encoder->stderr_s * 1e6,
      e_ga * 1e6, r.gyro_accel->stderr_s * 1e6, r.gyro_encoder->hysteresis_deg,
      r.gyro_encoder->hysteresis_stderr_deg);
  return r;
}

// At least 19 of 20 within 3 stderr: for n seeds, at most n/20 outside.
void expect_three_sigma(const Tally& t) {
  const int allowed = t.runs / 20;
  EXPECT_GE(t.ge_within_3sigma, t.runs - allowed);
  EXPECT_GE(t.ga_within_3sigma, t.runs - allowed);
}

TEST(SimAccuracy, MultiRateGradeRandomDelays) {
  Tally t;
  for (int s = 1; s <= seeds(); ++s) {
    const AnalysisResult r = check_multi_rate(grade(100 + s), t);
    if (r.gyro_encoder) {
      EXPECT_TRUE(r.gyro_encoder->linear) << "seed " << s << " p " << r.gyro_encoder->p_value;
    }
  }
  expect_three_sigma(t);
}

TEST(SimAccuracy, OneInnerRateOnly) {
  sim::CaptureProgram p;
  p.inner_rates_dps = {6};
  p.cycles = 4;
  for (int s = 1; s <= seeds(); ++s) {
    const sim::WorldConfig c = grade(200 + s);
    const AnalysisResult r = analyze_series(simulate(c, p));
    ASSERT_TRUE(r.gyro_encoder && r.gyro_accel);
    EXPECT_LE(std::abs(r.gyro_encoder->delay_s - c.encoder_delay_s), kGeSingleRateTolS) << s;
    EXPECT_LE(std::abs(r.gyro_accel->delay_s - c.accel_delay_s), kGaSingleRateTolS) << s;
    EXPECT_FALSE(r.gyro_encoder->linearity_checked);
    EXPECT_FALSE(r.gyro_accel->consistency_checked);  // one up and one down flip
    EXPECT_EQ(r.gyro_accel->flips.size(), 2u);
  }
}

// The phase of the error walks round the circle with the seed: its value at the turn-round and stop
// angle (0 deg) is what a window reaching into the outer flip used to turn into a bias of ~1 us.
TEST(SimAccuracy, FirstHarmonicEncoderError) {
  Tally t;
  for (int s = 1; s <= seeds(); ++s) {
    sim::WorldConfig c = grade(300 + s);
    c.inner_encoder.harmonic_amp_deg = 0.005;
    c.inner_encoder.harmonic_phase_deg = std::fmod(360.0 * s / std::max(seeds(), 4) + 90.0, 360.0);
    check_multi_rate(c, t);
  }
  expect_three_sigma(t);
}

// The scheme moves the outer gimbal right after the inner one stops (and the reverse): with the
// encoders leading or lagging by a frame's fraction the two motions touch. No heading window may
// reach into the outer motion, where cos(phi_out) changes under the inner encoder's error.
TEST(SimAccuracy, HeadingWindowsStopAtTheOuterMotion) {
  // The last sample of a stop may already see the outer start (a frame's fraction, ~1e-4 deg);
  // padding into the flip reached tens of degrees.
  constexpr double kOuterRestDeg = 0.01;
  for (const double delay : {2e-3, 6e-4, -5.1e-4, -1.5e-3}) {
    sim::WorldConfig c;
    c.make_ideal();
    c.encoder_delay_s = delay;
    const CaptureSeries series = simulate(c, multi_rate());
    const Segmentation seg = segment(series);
    ASSERT_EQ(seg.inner_runs.size(), 6u) << delay;
    for (const InnerRun& run : seg.inner_runs) {
      const double outer0 = series.encoders.outer_deg[run.first];
      for (std::size_t k = run.window_first; k <= run.window_last; ++k) {
        ASSERT_NEAR(series.encoders.outer_deg[k], outer0, kOuterRestDeg)
            << "delay " << delay << " t " << series.points[k].time_s;
      }
    }
  }
}

// Ideal sensors, so any error is the model's: the harmonic's value at the stop angle (phase 90 or
// 270 deg) with a 2 ms delay once gave 0.9 us and chi2/dof 5-20.
TEST(SimAccuracy, FirstHarmonicAtTheStopAngleIdealSensors) {
  for (const double phase : {90.0, 270.0}) {
    sim::WorldConfig c;
    c.make_ideal();
    c.encoder_delay_s = 2e-3;
    c.accel_delay_s = 5e-4;
    c.inner_encoder.harmonic_amp_deg = 0.005;
    c.inner_encoder.harmonic_phase_deg = phase;
    const AnalysisResult r = analyze_series(simulate(c, multi_rate()));
    ASSERT_TRUE(r.gyro_encoder) << r.gyro_encoder_reason;
    EXPECT_NEAR(r.gyro_encoder->delay_s, 2e-3, 0.1e-6) << phase;
    EXPECT_LE(r.gyro_encoder->stderr_s, 0.1e-6) << phase;
    EXPECT_NEAR(r.gyro_encoder->hysteresis_deg, 0.0, 2e-6) << phase;
    for (const HeadingRunFit& run : r.gyro_encoder->runs) {
      EXPECT_LT(run.chi2_per_dof, 1.5) << phase << " run at " << run.start_s << " s";
    }
  }
}

TEST(SimAccuracy, HysteresisIsRecoveredAndSignificant) {
  Tally t;
  for (int s = 1; s <= seeds(); ++s) {
    sim::WorldConfig c = grade(400 + s);
    c.inner_encoder.hysteresis_deg = 2e-4;
    const AnalysisResult r = check_multi_rate(c, t);
    ASSERT_TRUE(r.gyro_encoder);
    EXPECT_NEAR(r.gyro_encoder->hysteresis_deg, 2e-4, kHysteresisTolDeg) << s;
    EXPECT_TRUE(r.gyro_encoder->hysteresis_significant) << s;
  }
  expect_three_sigma(t);
}

TEST(SimAccuracy, Latitude30AndInitialAttitudeError) {
  Tally t;
  for (int s = 1; s <= seeds(); ++s) {
    sim::WorldConfig c = grade(500 + s);
    c.site.lat_deg = 30;
    c.initial_attitude_error_arcsec = {10, 10, 30};
    const AnalysisResult r = check_multi_rate(c, t);
    if (r.gyro_accel) {
      EXPECT_NEAR(r.gyro_accel->gravity_mps2, 9.793093, 1e-5);
    }
  }
  expect_three_sigma(t);
}

TEST(SimAccuracy, BitErrorsAndDroppedFrames) {
  Tally t;
  for (int s = 1; s <= seeds(); ++s) {
    sim::WorldConfig c = grade(600 + s);
    c.link.bit_error_rate = 1e-5;
    c.link.frame_drop_rate = 1e-3;
    const AnalysisResult r = check_multi_rate(c, t);
    EXPECT_GT(r.frames.crc_errors, 0u);
    EXPECT_GT(r.frames.counter_gaps, 0u);
  }
  expect_three_sigma(t);
}

TEST(SimAccuracy, PapersCaseStairsAndVelocityStep) {
  sim::WorldConfig c;
  c.encoder_delay_s = 3.5e-4;
  c.accel_delay_s = 5.2e-4;
  c.make_ideal();
  const AnalysisResult r = analyze_series(simulate(c, multi_rate()));
  ASSERT_TRUE(r.gyro_encoder && r.gyro_accel);
  const double paper_deg[] = {7.0e-4, 4.2e-3, 8.4e-3};
  ASSERT_EQ(r.gyro_encoder->rates.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r.gyro_encoder->rates[i].stair_deg, paper_deg[i], kPaperRelTol * paper_deg[i]);
  }
  ASSERT_EQ(r.gyro_accel->flips.size(), 6u);
  for (const FlipEvent& f : r.gyro_accel->flips) {
    EXPECT_NEAR(std::abs(f.stair_mps), 0.016, kPaperRelTol * 0.016);
    EXPECT_GT(f.stair_mps * f.angle_deg, 0);  // positive dt_ga: dv along x_b = g dt dtheta
  }
}

TEST(SimAccuracy, PapersCaseWithSensorGrade) {
  sim::WorldConfig c;
  c.encoder_delay_s = 3.5e-4;
  c.accel_delay_s = 5.2e-4;
  const AnalysisResult r = analyze_series(simulate(c, multi_rate()));
  ASSERT_TRUE(r.gyro_encoder && r.gyro_accel);
  const double paper_deg[] = {7.0e-4, 4.2e-3, 8.4e-3};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r.gyro_encoder->rates[i].stair_deg, paper_deg[i], kPaperRelTol * paper_deg[i]);
  }
  // Up and down flips: the bias term (same sign) cancels in the mean of |dv|.
  double sum = 0;
  for (const FlipEvent& f : r.gyro_accel->flips) sum += std::abs(f.stair_mps);
  EXPECT_NEAR(sum / static_cast<double>(r.gyro_accel->flips.size()), 0.016, kPaperRelTol * 0.016);
}

// The verify step's premise: compensated with the true delays, the unit shows no stair left, so
// what the estimators find is noise about zero (the simulated unit's encoder interpolation once
// left a 4-sigma residual of 2 us that the estimators faithfully reported).
TEST(SimAccuracy, CompensatedWithTheTruthLeavesOnlyNoise) {
  Tally t;
  for (int s = 1; s <= seeds(); ++s) {
    sim::WorldConfig c = grade(300 + s);
    sim::CaptureProgram p = multi_rate();
    p.compensation_s = std::array<double, 2>{c.encoder_delay_s, c.accel_delay_s};
    const AnalysisResult r = analyze_series(simulate(c, p));
    ASSERT_TRUE(r.gyro_encoder && r.gyro_accel) << "seed " << s;
    ++t.runs;
    t.ge_within_3sigma += ::testing::Value(r.gyro_encoder->delay_s,
                                           IsWithinStdErrors(0.0, r.gyro_encoder->stderr_s, 3));
    t.ga_within_3sigma +=
        ::testing::Value(r.gyro_accel->delay_s, IsWithinStdErrors(0.0, r.gyro_accel->stderr_s, 3));
    EXPECT_TRUE(r.gyro_encoder->linear) << "seed " << s << " p " << r.gyro_encoder->p_value;
    std::printf("seed %d  dt_ge %.3e (stderr %.1e)  dt_ga %.3e (stderr %.1e)  delays %.2e %.2e\n",
                s, r.gyro_encoder->delay_s, r.gyro_encoder->stderr_s, r.gyro_accel->delay_s,
                r.gyro_accel->stderr_s, c.encoder_delay_s, c.accel_delay_s);
  }
  expect_three_sigma(t);
}

TEST(SimAccuracy, StairNotScalingWithRateIsNotLinear) {
  // Three captures joined in time: the 12 deg/s one with half the delay, so its stair equals the
  // 6 deg/s stair instead of doubling.
  CaptureSeries joined;
  std::vector<NavPoint>& points = joined.points;
  // Each part's encoder angles continue the last part's by the shorter way round, as one capture.
  const auto append_track = [](std::vector<double>& to, const std::vector<double>& from) {
    const double turns = to.empty() ? 0.0 : std::round((to.back() - from.front()) / 360.0);
    for (const double deg : from) to.push_back(deg + 360.0 * turns);
  };
  double t0 = 0;
  const double delays[] = {3.5e-4, 3.5e-4, 1.75e-4};
  const double rates[] = {1, 6, 12};
  for (int i = 0; i < 3; ++i) {
    sim::WorldConfig c;
    c.encoder_delay_s = delays[i];
    c.seed = 700 + i;
    sim::CaptureProgram p;
    p.inner_rates_dps = {rates[i]};
    p.cycles = 1;
    CaptureSeries part = simulate(c, p);
    for (NavPoint pt : part.points) {
      pt.time_s += t0;
      points.push_back(pt);
    }
    append_track(joined.encoders.inner_deg, part.encoders.inner_deg);
    append_track(joined.encoders.outer_deg, part.encoders.outer_deg);
    joined.pitch_deg.insert(joined.pitch_deg.end(), part.pitch_deg.begin(), part.pitch_deg.end());
    t0 = points.back().time_s + 1.0 / rins_io::kNavRateHz;
    joined.frames.nav += part.frames.nav;
    joined.lat_deg = part.lat_deg;
    joined.height_m = part.height_m;
  }
  const AnalysisResult r = analyze_series(joined);
  ASSERT_TRUE(r.gyro_encoder);
  EXPECT_TRUE(r.gyro_encoder->linearity_checked);
  EXPECT_FALSE(r.gyro_encoder->linear) << "p " << r.gyro_encoder->p_value;
}

}  // namespace
}  // namespace hilt::estimation
