#include "harness/report/report_plots.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "estimation/gravity.hpp"

namespace hilt::harness {
namespace {

using ::testing::HasSubstr;

constexpr double kFrameS = 0.005;
constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kLineTol = 1e-12;
constexpr double kPlotTolMdeg = 1e-3;

TurnRoundEvent event(double rate_dps, double stair_deg, double stderr_deg) {
  TurnRoundEvent e;
  e.rate_dps = rate_dps;
  e.stair_deg = stair_deg;
  e.stair_stderr_deg = stderr_deg;
  return e;
}

TEST(StairsByRate, GroupsRatesWithinTwoPercentAndAverages) {
  const std::vector<TurnRoundEvent> events = {event(6.0, 4.0e-3, 1e-6), event(1.0, 7.0e-4, 1e-6),
                                              event(6.05, 4.4e-3, 1e-6), event(12.0, 8.4e-3, 2e-6)};
  const std::vector<RateStair> stairs = stairs_by_rate(events);
  ASSERT_EQ(stairs.size(), 3u);
  EXPECT_NEAR(stairs[0].rate_dps, 1.0, kLineTol);
  EXPECT_EQ(stairs[1].events, 2);
  EXPECT_NEAR(stairs[1].rate_dps, 6.025, kLineTol);
  EXPECT_NEAR(stairs[1].stair_deg, 4.2e-3, kLineTol);
  // Two events 4e-4 apart: the scatter (2e-4) dominates the fits' error (7e-7).
  EXPECT_NEAR(stairs[1].stderr_deg, 2e-4, 1e-9);
  EXPECT_NEAR(stairs[2].stderr_deg, 2e-6, kLineTol);  // one event: its fit error
}

TEST(FitStairLine, RecoversSlopeAndInterceptAndNeedsTwoRates) {
  constexpr double kDtGe = 3.5e-4, kH = 2e-4;
  std::vector<RateStair> stairs;
  for (double rate : {1.0, 6.0, 12.0}) stairs.push_back({rate, 2 * kDtGe * rate + kH, 1e-6, 1});
  const std::optional<StairLine> line = fit_stair_line(stairs);
  ASSERT_TRUE(line);
  EXPECT_NEAR(line->dt_ge_s, kDtGe, kLineTol);
  EXPECT_NEAR(line->h_deg, kH, kLineTol);
  EXPECT_GT(line->dt_ge_stderr_s, 0);
  // Formal error of the slope with σ = 1e-6° at 1, 6, 12 °/s: sqrt(Σw / det).
  const double sw = 3e12, sx = 2 * 19 * 1e12, sxx = 4 * 181 * 1e12;
  EXPECT_NEAR(line->dt_ge_stderr_s, std::sqrt(sw / (sw * sxx - sx * sx)), 1e-15);
  EXPECT_FALSE(fit_stair_line({stairs[0]}));
}

// Inner +360°, -360° at `rate` with heading offset ±ω·dt_ge, then a +180° flip with g·dt_ga·Δθ.
CaptureSeries scheme_series(double rate_dps, double dt_ge_s, double dt_ga_s) {
  std::vector<rins::NavSample> samples;
  double inner = 0, outer = 0, t = 0, vel = 0;
  auto push = [&](double heading) {
    rins::NavSample s;
    s.time_s = t;
    s.lat_deg = 45;
    s.heading_deg = std::fmod(heading + 360.0, 360.0);
    s.vel_east_mps = vel;
    s.inner_deg = std::fmod(std::fmod(inner, 360.0) + 360.0, 360.0);
    s.outer_deg = std::fmod(outer, 360.0);
    samples.push_back(s);
    t += kFrameS;
  };
  for (int i = 0; i < 1000; ++i) push(0);
  for (int dir : {1, -1}) {
    for (double moved = 0; moved < 360.0; moved += rate_dps * kFrameS) {
      inner += dir * rate_dps * kFrameS;
      push(dir * rate_dps * dt_ge_s);
    }
  }
  const double g = estimation::wgs84_gravity_mps2(45, 0);
  for (double moved = 0; moved < 180.0; moved += 30.0 * kFrameS) {
    outer += 30.0 * kFrameS;
    vel = g * dt_ga_s * outer * kDegToRad;
    push(0);
  }
  for (int i = 0; i < 2000; ++i) push(0);
  return to_capture_series(samples);
}

std::vector<AnalysedCapture> scheme(double rate_dps, double dt_ge_s, double dt_ga_s) {
  AnalysedCapture c;
  c.name = "synthetic.rins";
  c.series = scheme_series(rate_dps, dt_ge_s, dt_ga_s);
  c.events = find_capture_events(c.series);
  return {c};
}

TEST(TurnRoundPlots, OnePlotPerRateWithDataFitsAndTheStairInTheNote) {
  const std::vector<AnalysedCapture> captures = scheme(12.0, 3.5e-4, 5.2e-4);
  ASSERT_EQ(captures[0].events.turn_rounds.size(), 1u);
  const std::vector<Plot> plots = turn_round_plots(captures, "test");
  ASSERT_EQ(plots.size(), 1u);
  const Plot& p = plots[0];
  EXPECT_THAT(p.title, HasSubstr("12.0 °/s (test)"));
  ASSERT_EQ(p.series.size(), 3u);  // data, fit before, fit after
  const PlotSeries& data = p.series[0];
  ASSERT_GT(data.points.size(), 100u);
  const double stair_mdeg = 2 * 12.0 * 3.5e-4 * 1e3;  // 8.4 mdeg
  EXPECT_NEAR(data.points.front().y, 0.0, kPlotTolMdeg);
  EXPECT_NEAR(data.points.back().y, stair_mdeg, kPlotTolMdeg);  // normalised: positive step
  EXPECT_LT(data.points.front().x, -4.0);
  EXPECT_GT(data.points.back().x, 4.0);
  EXPECT_NEAR(p.series[2].points.front().y, stair_mdeg, kPlotTolMdeg);  // after-fit at t = 0
  EXPECT_NEAR(p.series[2].points.front().x, 0.0, kLineTol);
  ASSERT_EQ(p.bands.size(), 1u);
  EXPECT_LT(p.bands[0].x0, 0);
  EXPECT_GT(p.bands[0].x1, 0);
  EXPECT_THAT(p.note, HasSubstr("stair 8.4000"));
  EXPECT_THAT(p.note, HasSubstr("350.0 µs"));
}

TEST(FlipPlots, VelocityStepAndDtGaInTheNote) {
  const std::vector<Plot> plots = flip_plots(scheme(6.0, 3.5e-4, 5.2e-4), "");
  ASSERT_EQ(plots.size(), 1u);
  EXPECT_THAT(plots[0].title, HasSubstr("Flip +180° at 30 °/s"));
  const double dv_mmps = estimation::wgs84_gravity_mps2(45, 0) * 5.2e-4 * std::numbers::pi * 1e3;
  EXPECT_NEAR(plots[0].series[0].points.back().y, dv_mmps, 0.01);
  EXPECT_NEAR(plots[0].bands[0].x1 - plots[0].bands[0].x0, 6.0, 0.05);  // 180° at 30 °/s
  EXPECT_THAT(plots[0].note, HasSubstr("dt_ga 520.0 µs"));
}

TEST(StairRatePlot, ErrorBarsAndTheGivenLine) {
  const std::vector<RateStair> stairs = {{1, 7e-4, 1e-6, 1}, {6, 4.2e-3, 1e-6, 1}};
  const StairLine line{3.5e-4, 1e-7, 0, 1e-6, "estimation library"};
  const Plot p = stair_rate_plot(stairs, line, "");
  ASSERT_EQ(p.series.size(), 2u);
  EXPECT_EQ(p.series[0].style, SeriesStyle::error_bars);
  EXPECT_EQ(p.series[0].y_err.size(), 2u);
  EXPECT_NEAR(p.series[0].points[1].y, 4.2, kLineTol);  // mdeg
  EXPECT_NEAR(p.series[1].points[0].y, 0.0, kLineTol);  // intercept h
  EXPECT_THAT(p.series[1].label, HasSubstr("estimation library"));
  EXPECT_THAT(p.note, HasSubstr("dt_ge = 350.00 ± 0.10 µs"));
  EXPECT_THAT(stair_rate_plot({stairs[0]}, std::nullopt, "").note, HasSubstr("one rate only"));
}

TEST(CaptureSections, ThreeSectionsAndNotesWhenNothingIsFound) {
  // Two captures, one rate each: one turn-round plot per rate, one stair plot with a line.
  std::vector<AnalysedCapture> captures = scheme(6.0, 3.5e-4, 5.2e-4);
  captures.push_back(scheme(12.0, 3.5e-4, 5.2e-4)[0]);
  const auto sections = capture_sections(captures, {"after compensation", {}, {}});
  ASSERT_EQ(sections.size(), 3u);
  EXPECT_THAT(sections[0].title, HasSubstr("after compensation"));
  EXPECT_THAT(sections[0].text, HasSubstr("synthetic.rins"));
  EXPECT_EQ(sections[0].plots.size(), 2u);
  ASSERT_EQ(sections[1].plots.size(), 1u);
  EXPECT_THAT(sections[1].plots[0].note, HasSubstr("dt_ge = 350.00"));
  EXPECT_EQ(sections[2].plots.size(), 2u);
  ASSERT_EQ(sections[0].notes.size(), 2u);  // one line per capture
  EXPECT_THAT(sections[0].notes[0], HasSubstr("synthetic.rins: "));
  EXPECT_THAT(sections[0].notes[0], HasSubstr("0 CRC errors"));
  EXPECT_THAT(sections[0].notes[0], HasSubstr("1 turn-rounds, 1 flips plotted"));

  EXPECT_THAT(sections[0].text, HasSubstr("display fits"));
  for (AnalysedCapture& c : captures) {
    c.estimator_turn_rounds = c.estimator_flips = true;
    c.flip_notes = {"dt_ga from the estimator"};
  }
  const auto estimated = capture_sections(captures, {});
  EXPECT_THAT(estimated[0].text, HasSubstr("estimation library's fitted heading"));
  EXPECT_THAT(estimated[2].text, HasSubstr("estimation library's fitted velocity"));
  EXPECT_THAT(estimated[2].notes, ::testing::Contains("synthetic.rins: dt_ga from the estimator"));

  const auto empty = capture_sections({}, {});
  ASSERT_EQ(empty.size(), 3u);
  EXPECT_THAT(empty[0].notes, ::testing::Contains(HasSubstr("No turn-rounds")));
  EXPECT_THAT(empty[2].notes, ::testing::Contains(HasSubstr("No outer flips")));
}

}  // namespace
}  // namespace hilt::harness
