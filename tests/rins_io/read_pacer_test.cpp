// ReadPacer: the wait between reads follows the stream's rate, on a virtual clock.
#include "rins_io/read_pacer.hpp"

#include <gtest/gtest.h>

namespace hilt::rins_io {
namespace {

using Clock = ReadPacer::Clock;
using std::chrono::milliseconds;

const Clock::time_point kT0 = Clock::time_point{} + std::chrono::hours(1);

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

TEST(ReadPacer, ReadsAgainAtOnceUntilTheRateIsKnown) {
  ReadPacer pacer;
  pacer.on_read(148, kT0);
  EXPECT_EQ(pacer.next_read(), kT0);
  EXPECT_EQ(pacer.rate_bytes_per_s(), 0);
}

TEST(ReadPacer, WaitsForAKibibyteAtTheMeasuredRate) {
  ReadPacer pacer;
  pacer.on_read(148, kT0);
  // 14.8 kB/s: 1024 bytes take 69 ms, more than the 50 ms cap.
  pacer.on_read(148, kT0 + milliseconds(10));
  EXPECT_DOUBLE_EQ(pacer.rate_bytes_per_s(), 14'800);
  EXPECT_NEAR(ms_between(kT0, pacer.next_read()), 60, 1e-6);
  // 148 kB/s: 1024 bytes in 6.92 ms.
  pacer.on_read(1480, kT0 + milliseconds(20));
  EXPECT_DOUBLE_EQ(pacer.rate_bytes_per_s(), 148'000);
  EXPECT_NEAR(ms_between(kT0 + milliseconds(20), pacer.next_read()), 1024.0 / 148.0, 1e-6);
}

TEST(ReadPacer, AStreamThatSpeedsUpIsReadSooner) {
  ReadPacer pacer({.bytes_per_read = 1000, .max_wait = milliseconds(50)});
  pacer.on_read(100, kT0);
  pacer.on_read(100, kT0 + milliseconds(5));  // 20 kB/s: wait the cap
  EXPECT_NEAR(ms_between(kT0 + milliseconds(5), pacer.next_read()), 50, 1e-6);
  // 50 ms later 100x as much arrived (2 MB/s): the next read is 0.5 ms away.
  pacer.on_read(100'000, kT0 + milliseconds(55));
  EXPECT_NEAR(ms_between(kT0 + milliseconds(55), pacer.next_read()), 0.5, 1e-6);
}

TEST(ReadPacer, SilenceForgetsTheRate) {
  ReadPacer pacer;
  pacer.on_read(148, kT0);
  pacer.on_read(148, kT0 + milliseconds(5));
  pacer.on_read(0, kT0 + milliseconds(200));  // the read timed out
  EXPECT_EQ(pacer.next_read(), kT0 + milliseconds(200));
  // The first bytes after the silence say nothing of the new rate: read again at once.
  pacer.on_read(148, kT0 + milliseconds(900));
  EXPECT_EQ(pacer.next_read(), kT0 + milliseconds(900));
  pacer.on_read(2960, kT0 + milliseconds(901));  // 2.96 MB/s
  EXPECT_NEAR(ms_between(kT0 + milliseconds(901), pacer.next_read()), 1024.0 / 2960.0, 1e-6);
}

}  // namespace
}  // namespace hilt::rins_io
