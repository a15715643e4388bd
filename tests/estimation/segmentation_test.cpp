#include "estimation/segmentation.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/estimation/synthetic_capture.hpp"

namespace hilt::estimation {
namespace {

using testing::SyntheticCapture;
using testing::SyntheticOptions;

constexpr double kRateTolDps = 1e-3;
constexpr double kAngleTolDeg = 1e-3;

Segmentation segment_synthetic(const SyntheticOptions& o) {
  return segment(series_from_samples(testing::to_samples(SyntheticCapture(o).frames())));
}

TEST(Segmentation, FindsTheSchemeOfEveryRate) {
  SyntheticOptions o;  // 1, 6, 12 deg/s, one cycle, steps 1-4
  const Segmentation seg = segment_synthetic(o);
  ASSERT_EQ(seg.inner_runs.size(), 6u);  // steps 1 and 3 of three blocks
  ASSERT_EQ(seg.passes.size(), 12u);
  ASSERT_EQ(seg.outer_moves.size(), 6u);
  int turns = 0, starts = 0, stops = 0;
  for (const InnerTransition& t : seg.transitions) {
    EXPECT_TRUE(t.usable());
    turns += t.kind == TransitionKind::kTurnRound;
    starts += t.kind == TransitionKind::kStart;
    stops += t.kind == TransitionKind::kStop;
  }
  EXPECT_EQ(turns, 6);
  EXPECT_EQ(starts, 6);
  EXPECT_EQ(stops, 6);
  const double rates[] = {1, 1, 1, 1, 6, 6, 6, 6, 12, 12, 12, 12};
  for (std::size_t i = 0; i < seg.passes.size(); ++i) {
    EXPECT_NEAR(seg.passes[i].rate_dps, rates[i], kRateTolDps) << i;
    EXPECT_EQ(seg.passes[i].direction, i % 2 == 0 ? 1 : -1) << i;
    EXPECT_TRUE(seg.passes[i].has_cruise());
  }
  // Outer flips: +180 then -180, 30 deg/s, steps 3 run with the outer at 180.
  for (std::size_t i = 0; i < seg.outer_moves.size(); ++i) {
    EXPECT_NEAR(seg.outer_moves[i].angle_deg, i % 2 == 0 ? 180 : -180, kAngleTolDeg);
    EXPECT_NEAR(seg.outer_moves[i].rate_dps, 30, kRateTolDps);
    EXPECT_FALSE(seg.outer_moves[i].inner_moved);
  }
  EXPECT_NEAR(seg.inner_runs[1].outer_deg, 180, kAngleTolDeg);
}

TEST(Segmentation, CruiseExcludesTheTransientsWithTheMargin) {
  SyntheticOptions o;
  o.rates_dps = {6};
  const CaptureSeries series =
      series_from_samples(testing::to_samples(SyntheticCapture(o).frames()));
  SegmentationOptions opt;
  const Segmentation seg = segment(series, opt);
  ASSERT_GE(seg.passes.size(), 2u);
  const InnerPass& p = seg.passes[0];
  // The move starts at rest_s = 10 s and accelerates for 6/50 = 0.12 s.
  const double cruise_start = series.points[p.cruise_first].time_s;
  EXPECT_GE(cruise_start, 10.12 + opt.transient_margin_s - 0.006);
  EXPECT_LE(cruise_start, 10.12 + opt.transient_margin_s + 0.011);
  // Every interval inside the cruise is within the rate band.
  for (std::size_t k = p.cruise_first + 1; k <= p.cruise_last; ++k) {
    const double rate = (series.encoders.inner_deg[k] - series.encoders.inner_deg[k - 1]) /
                        (series.points[k].time_s - series.points[k - 1].time_s);
    ASSERT_NEAR(rate, 6.0, 0.01) << k;
  }
}

TEST(Segmentation, DroppedFramesAndCounterWrapLeaveTheSegmentsAlone) {
  SyntheticOptions o;
  o.rates_dps = {12};
  o.drop_rate = 0.01;
  o.counter_start = 0xFFFFFFFFu - 3000;  // wraps during the first pass
  const Segmentation seg = segment_synthetic(o);
  EXPECT_EQ(seg.passes.size(), 4u);
  EXPECT_EQ(seg.outer_moves.size(), 2u);
  for (const InnerPass& p : seg.passes) EXPECT_NEAR(p.rate_dps, 12, kRateTolDps);
  for (const InnerTransition& t : seg.transitions) EXPECT_TRUE(t.usable());
}

TEST(Segmentation, EncoderWrapAt360IsUnwrapped) {
  std::vector<rins_io::NavSample> samples(3);
  const std::uint32_t counts[] = {rins_io::kEncoderCountsPerRev - 10, 5,
                                  rins_io::kEncoderCountsPerRev - 2};
  for (std::size_t k = 0; k < samples.size(); ++k) {
    samples[k].counter = static_cast<std::int64_t>(k);
    samples[k].time_s = static_cast<double>(k) / rins_io::kNavRateHz;
    samples[k].status = rins_io::kStatusNavValid;
    samples[k].inner_counts = counts[k];
    samples[k].outer_counts = counts[2 - k];
  }
  const EncoderTracks tracks = series_from_samples(samples).encoders;
  const double lsb = 360.0 / rins_io::kEncoderCountsPerRev;
  ASSERT_EQ(tracks.inner_deg.size(), 3u);
  EXPECT_NEAR(tracks.inner_deg[0], 360 - 10 * lsb, 1e-9);
  EXPECT_NEAR(tracks.inner_deg[1] - tracks.inner_deg[0], 15 * lsb, 1e-12);
  EXPECT_NEAR(tracks.inner_deg[2] - tracks.inner_deg[1], -7 * lsb, 1e-12);
  EXPECT_NEAR(tracks.outer_deg[1] - tracks.outer_deg[0], 7 * lsb, 1e-12);
  EXPECT_NEAR(tracks.outer_deg[2] - tracks.outer_deg[1], -15 * lsb, 1e-12);
}

TEST(Segmentation, CaptureStartingInMotionMarksThatStartUnusable) {
  SyntheticOptions o;
  o.rates_dps = {6};
  std::vector<rins_io::NavFrame> frames = SyntheticCapture(o).frames();
  frames.erase(frames.begin(), frames.begin() + 2100);  // cut the rest and 0.5 s of the pass
  const Segmentation seg = segment(series_from_samples(testing::to_samples(frames)));
  ASSERT_FALSE(seg.transitions.empty());
  EXPECT_EQ(seg.transitions.front().kind, TransitionKind::kStart);
  EXPECT_FALSE(seg.transitions.front().usable());
}

TEST(SegmentationOptions, ValidateNamesTheField) {
  SegmentationOptions o;
  EXPECT_EQ(o.validate(), "");
  o.min_cruise_s = 0;
  EXPECT_NE(o.validate().find("min_cruise_s"), std::string::npos);
}

}  // namespace
}  // namespace hilt::estimation
