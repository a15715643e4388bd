// The one counter rule (docs/rins-link.md "Counter continuity"): a restart is told from one bad
// frame by the frames that follow it.
#include "rins_io/counter_continuity.hpp"

#include <gtest/gtest.h>

namespace hilt::rins_io {
namespace {

TEST(CounterContinuity, NextGapAndWrap) {
  CounterContinuity c;
  EXPECT_EQ(c.step(0xFFFFFFFEu), CounterStep::kFirst);
  EXPECT_EQ(c.step(0xFFFFFFFFu), CounterStep::kNext);
  EXPECT_EQ(c.step(0u), CounterStep::kNext);  // the ICD's wrap at 2^32
  EXPECT_EQ(c.step(5u), CounterStep::kGap);
  EXPECT_EQ(c.last(), 5u);
}

TEST(CounterContinuity, OneCorruptedOrRepeatedFrameIsStaleAndTheStreamGoesOn) {
  CounterContinuity c;
  c.step(1000);
  EXPECT_EQ(c.step(17), CounterStep::kStale);    // a counter that passed the CRC corrupted
  EXPECT_EQ(c.step(1001), CounterStep::kNext);   // the stream as it was
  EXPECT_EQ(c.step(1001), CounterStep::kStale);  // repeated
  EXPECT_EQ(c.step(1002), CounterStep::kNext);
}

TEST(CounterContinuity, ACounterThatBeginsAgainAndGoesOnIsARestart) {
  CounterContinuity c;
  for (std::uint32_t k = 30000; k <= 30123; ++k) c.step(k);
  EXPECT_EQ(c.step(0), CounterStep::kStale);
  EXPECT_EQ(c.step(1), CounterStep::kStale);
  EXPECT_EQ(c.step(2), CounterStep::kStale);
  EXPECT_EQ(c.step(3), CounterStep::kRestart);  // kRestartConfirm frames followed on from 0
  EXPECT_EQ(c.restart_before(), 30123u);
  EXPECT_EQ(c.restart_first(), 0u);
  EXPECT_EQ(c.step(4), CounterStep::kNext);
  EXPECT_EQ(c.step(30124), CounterStep::kGap);  // forward from the new count: a gap, as any
}

}  // namespace
}  // namespace hilt::rins_io
