#include "harness/report/report_capture.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "estimation/gravity.hpp"
#include "report_test_support.hpp"
#include "tests/support/reference_samples.hpp"

namespace hilt::harness {
namespace {

namespace fs = std::filesystem;
constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kFrameS = 0.005;

// Sample truth (ideal-paper-1-6-12-steps1-2.json): dt_ge 3.5e-4 s, dt_ga 5.2e-4 s, g at 40°, 50 m.
constexpr double kPaperDtGeS = 3.5e-4;
constexpr double kPaperDtGaS = 5.2e-4;
constexpr double kPaperGravity = 9.801542568502226;
constexpr double kPaperDvMps = 0.016012076146068196;
constexpr double kIdealStairRelTol = 0.02;  // display fits on ideal data: within 2 %
constexpr double kIdealFlipRelTol = 0.03;
constexpr double kEventTimeTolS = 0.05;

TEST(FitLine, RecoversAnExactLineAndCountsTheWindow) {
  std::vector<double> t, y;
  for (int i = 0; i < 1000; ++i) {
    t.push_back(i * kFrameS);
    y.push_back(2.0 - 0.3 * (t.back() - 1.0));
  }
  const LineFit f = fit_line(t, y, 1.0, 2.0, 1.0);
  EXPECT_EQ(f.n, 201);
  EXPECT_NEAR(f.level, 2.0, 1e-12);
  EXPECT_NEAR(f.slope, -0.3, 1e-12);
  EXPECT_NEAR(f.level_stderr, 0.0, 1e-9);
  EXPECT_NEAR(f.at(3.0), 1.4, 1e-12);
  EXPECT_EQ(fit_line(t, y, 10.0, 11.0, 10.0).n, 0);  // outside the data
}

// A small kinematic scheme: inner +360°, -360° at `rate`, then an outer flip of +180° at 30 °/s,
// with the heading offset ±ω·dt_ge·cos φ_out and a velocity step of g·dt_ga·Δθ over the flip.
std::vector<rins::NavSample> synthetic_scheme(double rate_dps, double dt_ge_s, double dt_ga_s,
                                              double drift_dps) {
  std::vector<rins::NavSample> samples;
  const double g = estimation::wgs84_gravity_mps2(40.0, 0.0);
  double inner = 0, outer = 0, t = 0;
  auto push = [&](double heading_offset_deg, double vel_east) {
    rins::NavSample s;
    s.counter = static_cast<std::int64_t>(samples.size());
    s.time_s = t;
    s.lat_deg = 40.0;
    s.heading_deg = std::fmod(360.0 + heading_offset_deg + drift_dps * t, 360.0);
    s.vel_east_mps = vel_east;
    s.inner_deg = std::fmod(std::fmod(inner, 360.0) + 360.0, 360.0);
    s.outer_deg = std::fmod(std::fmod(outer, 360.0) + 360.0, 360.0);
    samples.push_back(s);
    t += kFrameS;
  };
  for (int i = 0; i < 2000; ++i) push(0, 0);  // rest
  const double offset = rate_dps * dt_ge_s;
  for (int dir : {1, -1}) {
    for (double moved = 0; moved < 360.0; moved += rate_dps * kFrameS) {
      inner += dir * rate_dps * kFrameS;
      push(dir * offset, 0);
    }
  }
  const double flip_rate = 30.0;
  double dv = 0;
  for (double moved = 0; moved < 180.0; moved += flip_rate * kFrameS) {
    outer += flip_rate * kFrameS;
    dv = g * dt_ga_s * outer * kDegToRad;
    push(0, dv);
  }
  for (int i = 0; i < 2000; ++i) push(0, dv);
  return samples;
}

TEST(FindCaptureEvents, SyntheticSchemeGivesTheStairAndTheFlipStep) {
  constexpr double kRate = 6.0, kDtGe = 3.5e-4, kDtGa = 5.2e-4;
  const CaptureSeries series = to_capture_series(synthetic_scheme(kRate, kDtGe, kDtGa, 1e-5));
  const CaptureEvents events = find_capture_events(series);
  ASSERT_EQ(events.turn_rounds.size(), 1u);
  const TurnRoundEvent& tr = events.turn_rounds[0];
  EXPECT_NEAR(tr.t_s, 10.0 + 60.0, kEventTimeTolS);
  EXPECT_NEAR(tr.rate_dps, kRate, 0.01);
  EXPECT_EQ(tr.dir_before, 1);
  EXPECT_EQ(tr.dir_after, -1);
  EXPECT_NEAR(tr.step_deg, -2 * kRate * kDtGe, 1e-6);  // heading drops at forward -> backward
  EXPECT_NEAR(tr.stair_deg, 2 * kRate * kDtGe, 1e-6);
  EXPECT_LT(tr.before.t1, tr.ramp_t0);
  EXPECT_GT(tr.after.t0, tr.ramp_t1);
  ASSERT_EQ(events.flips.size(), 1u);
  const FlipEvent& f = events.flips[0];
  EXPECT_NEAR(f.angle_deg, 180.0, 0.2);
  EXPECT_NEAR(f.rate_dps, 30.0, 0.1);
  EXPECT_NEAR(f.dt_ga_s, kDtGa, kDtGa * 0.01);
}

TEST(FindCaptureEvents, HeadingAcrossNorthDoesNotFakeAStair) {
  // Heading oscillating across 0/360 is unwrapped before fitting.
  std::vector<rins::NavSample> samples = synthetic_scheme(6.0, 0.0, 0.0, 0.0);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    samples[i].heading_deg = i % 2 ? 359.9999 : 0.0001;
  }
  const CaptureEvents events = find_capture_events(to_capture_series(samples));
  ASSERT_EQ(events.turn_rounds.size(), 1u);
  EXPECT_NEAR(events.turn_rounds[0].stair_deg, 0.0, 1e-5);
}

TEST(FindCaptureEvents, RestOnlyHasNoEvents) {
  std::vector<rins::NavSample> samples(4000);
  for (std::size_t i = 0; i < samples.size(); ++i) samples[i].time_s = i * kFrameS;
  const CaptureEvents events = find_capture_events(to_capture_series(samples));
  EXPECT_TRUE(events.turn_rounds.empty());
  EXPECT_TRUE(events.flips.empty());
}

TEST(FindCaptureEvents, SyntheticCaptureFileThroughTheParser) {
  const fs::path dir = fs::path(HILT_BINARY_DIR) / "test-output" / "report_capture_test";
  fs::create_directories(dir);
  const fs::path path = dir / "synthetic.rins";
  test_support::SyntheticScheme scheme;
  scheme.rates_dps = {1.0, 6.0};
  scheme.dt_ge_s = 2e-4;
  scheme.dt_ga_s = -3e-4;
  test_support::write_synthetic_capture(path, scheme);
  const AnalysedCapture c = analyse_capture(path);
  EXPECT_EQ(c.series.stats.crc_errors, 0u);
  EXPECT_EQ(c.series.size(), c.series.stats.nav);
  ASSERT_EQ(c.events.turn_rounds.size(), 4u);  // one per inner cycle
  for (const TurnRoundEvent& e : c.events.turn_rounds) {
    EXPECT_NEAR(e.stair_deg, 2 * e.rate_dps * 2e-4, 1e-6) << e.t_s;  // quantised encoders
  }
  ASSERT_EQ(c.events.flips.size(), 4u);
  for (const FlipEvent& f : c.events.flips) EXPECT_NEAR(f.dt_ga_s, -3e-4, 3e-6) << f.t_mid;
}

fs::path sample(const char* name) { return hilt::testing::reference_sample(name); }

TEST(FindCaptureEvents, PaperSampleGivesThePapersStairsAndFlips) {
  const fs::path path = sample("ideal-paper-1-6-12-steps1-2.rins");
  const CaptureSeries series = load_capture_series(path);
  EXPECT_EQ(series.stats.nav, 189932u);
  const CaptureEvents events = find_capture_events(series);
  EXPECT_NEAR(events.gravity_mps2, kPaperGravity, 1e-4);  // the capture's height is f32
  // Truth: reversals at 370.02, 801.46 and 903.12 s with φ_out 0, 180, 360 degrees.
  ASSERT_EQ(events.turn_rounds.size(), 3u);
  const double times[] = {370.02, 801.46, 903.12};
  const double rates[] = {1.0, 6.0, 12.0};
  const double steps[] = {-0.0007, 0.0042, -0.0084};  // expected_dheading_deg of the truth
  for (int i = 0; i < 3; ++i) {
    const TurnRoundEvent& e = events.turn_rounds[i];
    // Frame j carries the state at (j+1)T: the counter's time is one frame early.
    EXPECT_NEAR(e.t_s + kFrameS, times[i], kEventTimeTolS) << i;
    EXPECT_NEAR(e.rate_dps, rates[i], 0.01 * rates[i]) << i;
    EXPECT_NEAR(e.step_deg, steps[i], kIdealStairRelTol * std::abs(steps[i])) << i;
    EXPECT_NEAR(e.stair_deg, 2 * rates[i] * kPaperDtGeS, kIdealStairRelTol * std::abs(steps[i]))
        << i;
  }
  ASSERT_EQ(events.flips.size(), 3u);
  for (const FlipEvent& f : events.flips) {
    EXPECT_NEAR(f.angle_deg, 180.0, 0.1);
    EXPECT_NEAR(f.step_mps, kPaperDvMps, kIdealFlipRelTol * kPaperDvMps);
    EXPECT_NEAR(f.dt_ga_s, kPaperDtGaS, kIdealFlipRelTol * kPaperDtGaS);
  }
}

// Default sensor grade (bias, random walk): dt_ge 2.8e-4 s, dt_ga 6.1e-4 s, 6 and 12 °/s, steps
// 1-4.
TEST(FindCaptureEvents, GradeSampleDisplayFitsAreCloseToTheTruth) {
  constexpr double kTruthDtGeS = 2.8e-4, kTruthDtGaS = 6.1e-4;
  constexpr double kDisplayDtGeTolS = 5e-6;   // straight-line fits over 5 s, no nuisance model
  constexpr double kDisplayDtGaTolS = 25e-6;  // mean of an up and a down flip (bias term cancels)
  const fs::path path = sample("grade-6-12.rins");
  const CaptureEvents events = find_capture_events(load_capture_series(path));
  ASSERT_EQ(events.turn_rounds.size(), 4u);  // one per inner step and rate
  for (const TurnRoundEvent& e : events.turn_rounds) {
    EXPECT_NEAR(e.stair_deg / (2 * e.rate_dps), kTruthDtGeS, kDisplayDtGeTolS) << e.t_s;
  }
  ASSERT_EQ(events.flips.size(), 4u);  // +180, -180 at each rate
  for (std::size_t i = 0; i + 1 < events.flips.size(); i += 2) {
    EXPECT_NEAR(events.flips[i].angle_deg, 180.0, 0.1);
    EXPECT_NEAR(events.flips[i + 1].angle_deg, -180.0, 0.1);
    EXPECT_NEAR(0.5 * (events.flips[i].dt_ga_s + events.flips[i + 1].dt_ga_s), kTruthDtGaS,
                kDisplayDtGaTolS);
  }
}

}  // namespace
}  // namespace hilt::harness
