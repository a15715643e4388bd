#include "rins_io/capture_reader.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/error.hpp"

namespace hilt::rins {
namespace {

const std::filesystem::path kSamples = HILT_SAMPLES_DIR;

TEST(CounterUnwrapper, ContinuesPastTheWrap) {
  CounterUnwrapper u;
  EXPECT_EQ(u.unwrap(0xFFFFFFFFu), 0xFFFFFFFFll);
  EXPECT_EQ(u.unwrap(0), 0x100000000ll);
  EXPECT_EQ(u.unwrap(5), 0x100000005ll);
}

TEST(CaptureReader, MissingFileNamesIt) {
  try {
    read_nav_capture("/nonexistent/x.rins");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "cannot open /nonexistent/x.rins: No such file or directory");
  }
}

TEST(CaptureReader, GradeSampleHasEveryFrame) {
  const auto file = kSamples / "grade-6-12.rins";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "shared samples not found at " << kSamples;
  const NavCapture capture = read_nav_capture(file);
  EXPECT_EQ(capture.samples.size(), 82328u);  // truth: nav_sent, no faults injected
  EXPECT_EQ(capture.stats.crc_errors, 0u);
  EXPECT_EQ(capture.stats.bytes_skipped, 0u);
  EXPECT_EQ(capture.stats.counter_gaps, 0u);
  EXPECT_EQ(capture.samples.front().counter, 0);
  EXPECT_EQ(capture.samples.back().counter, 82327);
}

}  // namespace
}  // namespace hilt::rins
