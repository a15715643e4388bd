// A unit restart inside a capture (drill 10) and NAV-invalid frames (drill 11) in the estimators'
// series. Before this, SeriesBuilder dropped every frame after a restart as "counter did not
// advance" (out_of_order = the whole second side) and the estimators took the first side as the
// capture without a word; NAV-invalid frames were used as valid.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "estimation/analysis.hpp"
#include "estimation/series.hpp"
#include "rins_io/codec.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt::estimation {
namespace {

using ::testing::HasSubstr;

std::vector<rins_io::NavSample> samples(std::int64_t first, int n, std::uint16_t status) {
  std::vector<rins_io::NavSample> v;
  for (int k = 0; k < n; ++k) {
    rins_io::NavSample s;
    s.counter = first + k;
    s.time_s = static_cast<double>(s.counter) / rins_io::kNavRateHz;
    s.status = status;
    v.push_back(s);
  }
  return v;
}

TEST(StreamBreaks, ARestartEndsTheSeriesAndIsRecordedWhereItHappened) {
  std::vector<rins_io::NavSample> all = samples(30000, 2000, rins_io::kStatusNavValid);
  const std::vector<rins_io::NavSample> after = samples(0, 1000, rins_io::kStatusNavValid);
  all.insert(all.end(), after.begin(), after.end());
  const CaptureSeries series = series_from_samples(all);
  EXPECT_EQ(series.points.size(), 2000u);
  ASSERT_EQ(series.breaks.size(), 1u);
  EXPECT_EQ(series.breaks[0].points_before, 2000u);
  EXPECT_EQ(series.breaks[0].counter_before, 31999u);
  EXPECT_EQ(series.breaks[0].counter_after, 0u);
  // Not "1000 frames out of order" (what it said before): 3 frames held while the restart was
  // told from a bad frame, then the 997 frames of the second side.
  EXPECT_EQ(series.frames.out_of_order, 3u);
  EXPECT_EQ(series.frames.after_restart, 997u);
}

TEST(StreamBreaks, TheEstimatorsRefuseAStreamWithARestartNamingWhere) {
  std::vector<rins_io::NavSample> all = samples(30000, 2000, rins_io::kStatusNavValid);
  const std::vector<rins_io::NavSample> after = samples(0, 1000, rins_io::kStatusNavValid);
  all.insert(all.end(), after.begin(), after.end());
  try {
    analyze_samples(all, AnalysisOptions{});
    FAIL() << "a capture with a restart was estimated as one stream";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("the unit restarted after NAV point 2000 (counter 31999 then 0)"));
    EXPECT_THAT(e.what(), HasSubstr("separate streams"));
  }
}

TEST(StreamBreaks, AnalyzingACaptureFileWithARestartRefusesNamingTheFile) {
  std::vector<std::uint8_t> bytes;
  for (std::uint32_t k = 0; k < 600; ++k) {
    rins_io::NavFrame f{};
    f.counter = k < 400 ? 5000 + k : k - 400;  // the unit restarted after counter 5399
    f.status = rins_io::kStatusNavValid;
    rins_io::encode(f, bytes);
  }
  const hilt::testing::TempDir tmp("hilt-restart");
  const auto path = tmp.file("restart.rins");
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
  try {
    analyze_capture(path, AnalysisOptions{});
    FAIL() << "estimated across the restart";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path.string() + ": the unit restarted after NAV point 400 "
                                                    "(counter 5399 then 0)"));
  }
}

TEST(StreamBreaks, OneCorruptedCounterIsDroppedAndIsNoRestart) {
  std::vector<rins_io::NavSample> all = samples(100, 50, rins_io::kStatusNavValid);
  all[20].counter = 3;  // passed the CRC with a wrong counter
  const CaptureSeries series = series_from_samples(all);
  EXPECT_TRUE(series.breaks.empty());
  EXPECT_EQ(series.points.size(), 49u);
  EXPECT_EQ(series.frames.out_of_order, 1u);
}

TEST(StreamBreaks, NavInvalidFramesAreNotInTheSeries) {
  std::vector<rins_io::NavSample> all = samples(0, 600, rins_io::kStatusNavValid);
  for (int k = 200; k < 300; ++k) all[static_cast<std::size_t>(k)].status = 0;
  const CaptureSeries series = series_from_samples(all);
  EXPECT_EQ(series.points.size(), 500u);
  EXPECT_EQ(series.frames.nav_invalid, 100u);
  for (const NavPoint& p : series.points) EXPECT_FALSE(p.time_s >= 1.0 && p.time_s < 1.5);
}

}  // namespace
}  // namespace hilt::estimation
