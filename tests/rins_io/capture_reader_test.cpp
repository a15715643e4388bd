#include "rins_io/capture_reader.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "core/error.hpp"
#include "rins_io/codec.hpp"
#include "tests/support/reference_samples.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt::rins_io {
namespace {

using hilt::testing::reference_sample;
using hilt::testing::reference_truth;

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
  const NavCapture capture = read_nav_capture(reference_sample("grade-6-12.rins"));
  EXPECT_EQ(capture.samples.size(), 82328u);  // truth: nav_sent, no faults injected
  EXPECT_EQ(capture.stats.crc_errors, 0u);
  EXPECT_EQ(capture.stats.bytes_skipped, 0u);
  EXPECT_EQ(capture.stats.counter_gaps, 0u);
  EXPECT_EQ(capture.samples.front().counter, 0);
  EXPECT_EQ(capture.samples.back().counter, 82327);
}

// The NAV counters that arrived intact according to the truth: every cycle from counter_first,
// minus the dropped, the truncated and the corrupted NAV frames.
std::vector<std::uint32_t> intact_nav_counters(const nlohmann::json& truth) {
  const auto& stream = truth.at("stream");
  std::set<std::uint32_t> lost;
  for (const auto& c : stream.at("nav_dropped")) lost.insert(c.get<std::uint32_t>());
  for (const auto& c : stream.at("nav_truncated")) lost.insert(c.get<std::uint32_t>());
  for (const auto& f : stream.at("corrupted_frames")) {
    if (f.at("id").get<int>() == 0x01) lost.insert(f.at("counter").get<std::uint32_t>());
  }
  std::vector<std::uint32_t> out;
  const auto first = truth.at("counter_first").get<std::uint32_t>();
  const auto cycles = truth.at("n_cycles").get<std::uint32_t>();
  for (std::uint32_t j = 0; j < cycles; ++j) {
    const std::uint32_t counter = first + j;  // wraps modulo 2^32 like the unit's counter
    if (!lost.count(counter)) out.push_back(counter);
  }
  return out;
}

TEST(CaptureReader, FaultsSampleGivesExactlyTheIntactNavFramesOfItsTruth) {
  const auto file = reference_sample("faults-12dps.rins");
  const nlohmann::json truth = reference_truth("faults-12dps");
  const auto expected = intact_nav_counters(truth);
  const auto& stream = truth.at("stream");
  // Consistency of the truth itself: what was sent is what was not dropped or truncated.
  ASSERT_EQ(stream.at("nav_sent").get<std::size_t>(), truth.at("n_cycles").get<std::size_t>() -
                                                          stream.at("nav_dropped").size() -
                                                          stream.at("nav_truncated").size());

  const NavCapture capture = read_nav_capture(file);
  ASSERT_EQ(capture.samples.size(), expected.size());
  std::size_t mismatches = 0;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    if (static_cast<std::uint32_t>(capture.samples[i].counter) != expected[i]) ++mismatches;
  }
  EXPECT_EQ(mismatches, 0u);
  EXPECT_EQ(capture.stats.nav, expected.size());
  EXPECT_EQ(capture.stats.bytes, stream.at("bytes").get<std::uint64_t>());
  // Counter gaps: places where the next intact counter is not the previous + 1 (mod 2^32).
  std::uint64_t gaps = 0;
  for (std::size_t i = 1; i < expected.size(); ++i) {
    if (expected[i] != static_cast<std::uint32_t>(expected[i - 1] + 1)) ++gaps;
  }
  EXPECT_EQ(capture.stats.counter_gaps, gaps);
  EXPECT_GT(capture.stats.crc_errors, 0u);
  // Garbage bytes and the bytes of every dropped-in-part or corrupted frame are skipped.
  EXPECT_GE(capture.stats.bytes_skipped, stream.at("garbage_bytes").get<std::uint64_t>());
  // The counter wraps through 2^32 inside this file; the unwrapped counter keeps counting.
  EXPECT_EQ(capture.samples.front().counter, truth.at("counter_first").get<std::int64_t>());
  EXPECT_EQ(capture.samples.back().counter, truth.at("counter_first").get<std::int64_t>() +
                                                truth.at("n_cycles").get<std::int64_t>() - 1);
  constexpr double kTimeTolS = 1e-6;  // time_s near 2.1e7 s carries about 4e-9 s of rounding
  EXPECT_NEAR(
      capture.samples[1].time_s - capture.samples[0].time_s,
      static_cast<double>(capture.samples[1].counter - capture.samples[0].counter) / kNavRateHz,
      kTimeTolS);
}

// The file is parsed on a second thread, several 1 MiB chunks ahead: a handler that throws stops
// it (no hang, no frame delivered after the throw) and its exception reaches the caller.
TEST(CaptureReader, AHandlerThatThrowsStopsTheReadWithItsError) {
  const auto file = reference_sample("grade-6-12.rins");
  ASSERT_GT(std::filesystem::file_size(file), 3u << 20);  // several chunks and blocks
  struct Throws : NavSampleHandler {
    std::uint64_t seen = 0;
    void on_nav(const NavSample&) override {
      if (++seen == 20000) throw Error("enough");
    }
  } handler;
  EXPECT_THROW(read_capture(file, handler), Error);
  EXPECT_EQ(handler.seen, 20000u);
}

TEST(CaptureReader, FaultsSampleOtherFramesAreTheIntactImuAckAndUnknownFrames) {
  const auto file = reference_sample("faults-12dps.rins");
  const nlohmann::json truth = reference_truth("faults-12dps");
  const auto& stream = truth.at("stream");
  struct Count : NavSampleHandler {
    std::uint64_t imu = 0, ack = 0, unknown = 0;
    void on_nav(const NavSample&) override {}
    void on_other(const RawFrame& f) override {
      if (f.id == 0x02 && f.payload.size() == 52)
        ++imu;
      else if (f.id == 0x81 && f.payload.size() == 2)
        ++ack;
      else if (payload_size(f.id) < 0)
        ++unknown;
    }
  } count;
  const LinkStats stats = read_capture(file, count);
  std::uint64_t imu_corrupted = 0, other_corrupted = 0;
  for (const auto& f : stream.at("corrupted_frames")) {
    const int id = f.at("id").get<int>();
    if (id == 0x02)
      ++imu_corrupted;
    else if (id != 0x01)
      ++other_corrupted;
  }
  EXPECT_EQ(count.imu, stream.at("imu_sent").get<std::uint64_t>() - imu_corrupted);
  EXPECT_EQ(count.ack, stream.at("ack_frames").get<std::uint64_t>());
  EXPECT_EQ(count.unknown, stream.at("unknown_frames").get<std::uint64_t>() - other_corrupted);
  EXPECT_EQ(stats.other, count.imu + count.ack + count.unknown);
}

TEST(CaptureReader, CleanSamplesHaveEveryFrameAndNothingSkipped) {
  for (const char* name : {"grade-6-12", "ideal-paper-1-6-12-steps1-2"}) {
    const nlohmann::json truth = reference_truth(name);
    const NavCapture capture = read_nav_capture(reference_sample(std::string(name) + ".rins"));
    const auto sent = truth.at("stream").at("nav_sent").get<std::size_t>();
    EXPECT_EQ(capture.samples.size(), sent) << name;
    EXPECT_EQ(capture.stats.nav, sent) << name;
    EXPECT_EQ(capture.stats.other, 0u) << name;
    EXPECT_EQ(capture.stats.crc_errors, 0u) << name;
    EXPECT_EQ(capture.stats.bytes_skipped, 0u) << name;
    EXPECT_EQ(capture.stats.counter_gaps, 0u) << name;
    EXPECT_EQ(capture.stats.bytes, truth.at("stream").at("bytes").get<std::uint64_t>()) << name;
    EXPECT_EQ(capture.samples.front().counter, truth.at("counter_first").get<std::int64_t>());
    EXPECT_EQ(capture.samples.back().counter, truth.at("counter_last").get<std::int64_t>());
  }
}

// The reader maps regular files; a pipe takes the read() path and must give the same result.
TEST(CaptureReader, PipeAndMappedFileGiveTheSameFrames) {
  std::vector<std::uint8_t> bytes;
  for (std::uint32_t i = 0; i < 5000; ++i) encode(NavFrame{.counter = i}, bytes);
  bytes.push_back(0x00);
  const hilt::testing::TempDir tmp("hilt-capture-reader");
  const auto file = tmp.file("capture.rins");
  {
    std::ofstream out(file, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
  }
  const NavCapture mapped = read_nav_capture(file);
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  std::thread writer([&] {
    std::size_t at = 0;
    while (at < bytes.size()) {
      const auto n =
          ::write(fds[1], bytes.data() + at, std::min<std::size_t>(1000, bytes.size() - at));
      if (n <= 0) break;
      at += static_cast<std::size_t>(n);
    }
    ::close(fds[1]);
  });
  const NavCapture piped = read_nav_capture("/dev/fd/" + std::to_string(fds[0]));
  writer.join();
  ::close(fds[0]);
  EXPECT_EQ(mapped.stats, piped.stats);
  EXPECT_EQ(mapped.stats.nav, 5000u);
  EXPECT_EQ(mapped.stats.bytes_skipped, 1u);
  ASSERT_EQ(piped.samples.size(), 5000u);
  EXPECT_EQ(piped.samples.back().counter, 4999);
}

TEST(CaptureReader, DirectoryIsAnError) {
  const hilt::testing::TempDir tmp("hilt-capture-reader");
  EXPECT_THROW(read_nav_capture(tmp.path()), Error);
}

}  // namespace
}  // namespace hilt::rins_io
