// A second of NAV missing (NAV-invalid frames, a burst of lost frames) anywhere in ci-drill's
// scheme, on the simulator: it may cost the one inner transition whose ramp it hides, never the
// estimates. Before, a gap over the end of a flip left the next inner run's first point inside the
// flip (outer 168 deg instead of 180): cos(phi_out) 2 % off for the whole run, dt_ge 7 us off,
// linear false and a significant hysteresis (a drill cell of the suite failed so); a gap over the
// half angle moved the flip's step by up to 1 s and an extra bias term took the check's last degree
// of freedom.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "estimation/analysis.hpp"
#include "estimation/series.hpp"
#include "sim_series.hpp"

namespace hilt::estimation {
namespace {

constexpr double kTrueDtGe = 3.5e-4, kTrueDtGa = 5.2e-4;

// ci-drill's scheme (tests/integration/ci-drill.yaml): 6 and 12 deg/s, one cycle, 180 deg flips.
const std::vector<rins_io::NavSample>& clean_samples() {
  static const std::vector<rins_io::NavSample> samples = [] {
    sim::WorldConfig c;
    c.seed = 3;
    c.encoder_delay_s = kTrueDtGe;
    c.accel_delay_s = kTrueDtGa;
    sim::CaptureProgram p;
    p.inner_rates_dps = {6, 12};
    p.cycles = 1;
    return simulate_samples(c, p);
  }();
  return samples;
}

const AnalysisResult& clean() {
  static const AnalysisResult r = analyze_samples(clean_samples());
  return r;
}

// The capture with NAV invalid over [from_s, from_s + span_s).
AnalysisResult with_gap(double from_s, double span_s, std::uint64_t& invalid) {
  std::vector<rins_io::NavSample> samples = clean_samples();
  for (rins_io::NavSample& s : samples) {
    if (s.time_s >= from_s && s.time_s < from_s + span_s) s.status &= ~rins_io::kStatusNavValid;
  }
  const CaptureSeries series = series_from_samples(samples);
  invalid = series.frames.nav_invalid;
  return analyze_series(series);
}

std::size_t notes_with(const std::vector<std::string>& notes, const std::string& text) {
  std::size_t n = 0;
  for (const std::string& note : notes) n += note.find(text) != std::string::npos;
  return n;
}

TEST(NavGap, ASecondMissingOverAnyRampOrFlipCostsAtMostOneTransition) {
  const AnalysisResult& base = clean();
  ASSERT_TRUE(base.gyro_encoder && base.gyro_accel);
  ASSERT_EQ(base.gyro_encoder->events.size(), 12u);
  ASSERT_EQ(base.gyro_accel->flips.size(), 4u);
  // The gap begins half a second before each ramp, and before a flip's start, half angle and end.
  std::vector<double> starts;
  for (const InnerEvent& e : base.gyro_encoder->events) starts.push_back(e.ramp_start_s - 0.5);
  for (const FlipEvent& f : base.gyro_accel->flips) {
    for (double t : {f.start_s, f.mid_s, f.end_s}) starts.push_back(t - 0.5);
  }
  for (double from : starts) {
    SCOPED_TRACE("NAV invalid from t=" + std::to_string(from) + " s for 1 s");
    std::uint64_t invalid = 0;
    const AnalysisResult r = with_gap(from, 1.0, invalid);
    EXPECT_EQ(invalid, 200u);
    ASSERT_TRUE(r.gyro_encoder) << r.gyro_encoder_reason;
    ASSERT_TRUE(r.gyro_accel) << r.gyro_accel_reason;
    const GyroEncoderResult& ge = *r.gyro_encoder;
    const GyroAccelResult& ga = *r.gyro_accel;
    EXPECT_NEAR(ge.delay_s, base.gyro_encoder->delay_s, 0.5e-6);
    EXPECT_NEAR(ge.delay_s, kTrueDtGe, 1e-6);
    EXPECT_TRUE(ge.linear);
    EXPECT_FALSE(ge.hysteresis_significant);
    // A transition is lost only when the gap hides its ramp, and the notes say so.
    const std::size_t lost = base.gyro_encoder->events.size() - ge.events.size();
    EXPECT_LE(lost, 1u);
    EXPECT_EQ(notes_with(ge.notes, "s skipped: no NAV for 1.0"), lost);
    // No flip is lost, the bias stays one term and the flips are still checked against each other.
    EXPECT_EQ(ga.flips.size(), 4u);
    EXPECT_EQ(ga.accel_bias_x_mps2, 0.0);
    EXPECT_TRUE(ga.consistency_checked);
    EXPECT_TRUE(ga.consistent);
    EXPECT_NEAR(ga.delay_s, base.gyro_accel->delay_s, 4e-6);
  }
}

TEST(NavGap, MissingOverAQuarterOfAFlipHidesThatFlipWithANote) {
  const FlipEvent& flip = clean().gyro_accel->flips.at(1);
  const double span = 0.3 * (flip.end_s - flip.start_s);
  std::uint64_t invalid = 0;
  const AnalysisResult r = with_gap(flip.mid_s - span / 2, span, invalid);
  ASSERT_TRUE(r.gyro_accel) << r.gyro_accel_reason;
  EXPECT_EQ(r.gyro_accel->flips.size(), 3u);
  EXPECT_EQ(notes_with(r.gyro_accel->notes, "s skipped: no NAV for"), 1u);
  EXPECT_EQ(notes_with(r.gyro_accel->notes, "(over a quarter of it)"), 1u);
  EXPECT_EQ(invalid, static_cast<std::uint64_t>(std::llround(span * rins_io::kNavRateHz)));
}

}  // namespace
}  // namespace hilt::estimation
