#include "harness/report/report_sections.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "harness/report/report_text.hpp"
#include "report_test_support.hpp"

namespace hilt::report {
namespace {

namespace fs = std::filesystem;
using test_support::SyntheticScheme;
using ::testing::Contains;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

ReportCapture capture(const std::string& name, const SyntheticScheme& scheme) {
  const fs::path dir = fs::path(HILT_BINARY_DIR) / "test-output" / "report_sections_test";
  fs::create_directories(dir);
  test_support::write_synthetic_capture(dir / name, scheme);
  return load_report_capture(dir / name, name);
}

SyntheticScheme one_rate(double rate_dps) {
  SyntheticScheme scheme;
  scheme.rates_dps = {rate_dps};
  return scheme;
}

TEST(CaptureSections, EstimatedCapturesGiveThreeSectionsWithTheEstimatorsFigures) {
  // Two captures, one rate each: a turn-round plot per rate, one stair plot whose line is the
  // estimator's cross-rate fit over both, two flips each.
  const std::vector<ReportCapture> captures{capture("six.rins", one_rate(6.0)),
                                            capture("twelve.rins", one_rate(12.0))};
  const auto sections = capture_sections(captures, "after compensation");
  ASSERT_EQ(sections.size(), 3u);
  const ReportSection& heading = sections[0];
  EXPECT_EQ(heading.title, "Heading around the turn-rounds — after compensation");
  EXPECT_THAT(heading.text, HasSubstr("estimation library's fitted heading"));
  EXPECT_THAT(heading.text, HasSubstr("Captures: six.rins, twelve.rins."));
  EXPECT_THAT(heading.text, Not(HasSubstr("no estimate")));
  ASSERT_EQ(heading.plots.size(), 2u);
  EXPECT_THAT(heading.plots[0].title, HasSubstr("6.0 °/s"));
  EXPECT_THAT(heading.plots[1].title, HasSubstr("12.0 °/s"));
  // Stream statistics, then the estimator's figures of each capture.
  const std::size_t frames = captures[0].series().frames.nav;
  EXPECT_THAT(heading.notes[0],
              StartsWith("six.rins: " + std::to_string(frames) + " NAV frames over "));
  EXPECT_THAT(heading.notes[0], HasSubstr("0 CRC errors, 0 counter gaps, 0 bytes skipped; "
                                          "2 turn-rounds, 2 flips plotted"));
  EXPECT_THAT(heading.notes, Contains(StartsWith("twelve.rins: estimation library: dt_ge ")));

  const ReportSection& stair = sections[1];
  ASSERT_EQ(stair.plots.size(), 1u);
  ASSERT_EQ(stair.plots[0].series.size(), 2u);
  EXPECT_EQ(stair.plots[0].series[0].points.size(), 2u);
  EXPECT_THAT(stair.plots[0].series[1].label, HasSubstr("cross-rate fit over 2 captures"));
  const estimation::GyroEncoderResult combined = *combined_gyro_encoder(captures);
  EXPECT_THAT(stair.plots[0].note, HasSubstr("dt_ge = " + fixed(combined.delay_s * 1e6, 2)));
  ASSERT_EQ(stair.notes.size(), 2u);
  EXPECT_EQ(stair.notes[0], "6.00 °/s: stair " + fixed(combined.rates[0].stair_deg * 1e3, 4) +
                                " ± " + fixed(combined.rates[0].stderr_deg * 1e3, 4) +
                                " mdeg over 2 turn-round(s)");
  EXPECT_THAT(stair.notes[1], StartsWith("12.00 °/s: stair 8.40"));  // the truth, 8.4 mdeg

  const ReportSection& flips = sections[2];
  EXPECT_EQ(flips.plots.size(), 4u);
  EXPECT_THAT(flips.text, HasSubstr("estimation library's fitted velocity"));
  EXPECT_THAT(flips.notes, Contains(HasSubstr("dt_ga 520.0 µs (estimator's flips, 4 flips)")));
  EXPECT_THAT(flips.notes, Contains(StartsWith("six.rins: estimation library: dt_ga ")));
}

TEST(CaptureSections, WithoutAnEstimateRawPlotsAndTheReason) {
  const std::vector<ReportCapture> captures{
      capture("unestimable.rins", test_support::unestimable_scheme())};
  const auto sections = capture_sections(captures, "");
  ASSERT_EQ(sections.size(), 3u);
  EXPECT_EQ(sections[0].title, "Heading around the turn-rounds");
  EXPECT_THAT(sections[0].text, HasSubstr("no estimate"));
  EXPECT_THAT(sections[0].text, Not(HasSubstr("fitted heading")));
  EXPECT_EQ(sections[0].plots.size(), 2u);
  EXPECT_THAT(sections[0].notes,
              Contains("unestimable.rins: estimation library: no gyro-encoder result (no inner "
                       "transition between constant-rate plateaus); raw data plotted around its "
                       "segmentation's turn-rounds"));
  EXPECT_THAT(sections[0].notes[0], HasSubstr("4 turn-rounds, 4 flips plotted"));
  ASSERT_EQ(sections[1].plots.size(), 1u);
  EXPECT_THAT(sections[1].plots[0].note, HasSubstr("no gyro-encoder estimate"));
  EXPECT_TRUE(sections[1].notes.empty());
  EXPECT_EQ(sections[2].plots.size(), 4u);
  EXPECT_THAT(sections[2].notes,
              Contains("unestimable.rins: estimation library: no gyro-accelerometer result (no "
                       "outer flip with enough data before and after it); raw data plotted "
                       "around its segmentation's outer moves"));
}

TEST(CaptureSections, NoCapturesStillGiveTheSectionsWithNotes) {
  const auto empty = capture_sections({}, "");
  ASSERT_EQ(empty.size(), 3u);
  EXPECT_THAT(empty[0].notes, Contains(HasSubstr("No turn-rounds")));
  EXPECT_THAT(empty[1].plots[0].note, HasSubstr("no gyro-encoder estimate"));
  EXPECT_THAT(empty[2].notes, Contains(HasSubstr("No outer flips")));
}

}  // namespace
}  // namespace hilt::report
