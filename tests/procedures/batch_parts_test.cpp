// The engine's parts for a batch (docs/batch.md): the table barrier that holds each run before a
// table step until every run still going has reached it, and the attitude a unit reports on its
// socket's mounting.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "core/error.hpp"
#include "procedures/mounting.hpp"
#include "procedures/table_barrier.hpp"

namespace hilt::procedures {
namespace {

TEST(TableBarrier, ReleasesAStepOnlyWhenEveryRunStillGoingHasReachedIt) {
  TableBarrier barrier(3);
  barrier.arrive(0, 2, 10.0);
  EXPECT_FALSE(barrier.released(2));
  barrier.arrive(1, 2, 12.5);
  EXPECT_FALSE(barrier.released(2));
  barrier.leave(2);  // the third run ended (its unit's link was lost): it holds nobody back
  ASSERT_TRUE(barrier.released(2));
  EXPECT_EQ(*barrier.released(2), 12.5);  // the last arrival: a simulated rig catches up to it
  EXPECT_FALSE(barrier.released(5));      // the next table step waits again
  barrier.arrive(0, 5, 20.0);
  barrier.leave(1);
  EXPECT_EQ(*barrier.released(5), 20.0);
  EXPECT_THROW(TableBarrier(0), hilt::Error);
}

TEST(TableBarrier, ThreadsMeetAtEachStepInTurn) {
  constexpr int kRuns = 4, kSteps = 50;
  TableBarrier barrier(kRuns);
  std::atomic<int> passed[kSteps] = {};
  std::atomic<int> early{0};
  std::vector<std::jthread> runs;
  for (int r = 0; r < kRuns; ++r)
    runs.emplace_back([&, r] {
      for (int step = 0; step < kSteps; ++step) {
        barrier.arrive(r, step, step);
        while (!barrier.released(step)) std::this_thread::yield();
        // Nobody is past this step before everyone has reached it.
        if (step + 1 < kSteps && passed[step + 1].load() != 0) ++early;
        ++passed[step];
      }
      barrier.leave(r);
    });
  runs.clear();
  EXPECT_EQ(early.load(), 0);
  for (int step = 0; step < kSteps; ++step) EXPECT_EQ(passed[step].load(), kRuns) << step;
}

TEST(MountedAttitude, AZeroMountingIsTheTablesAttitude) {
  const Attitude a = mounted_attitude({-90, 10, 20}, {});
  EXPECT_DOUBLE_EQ(a.heading_deg, 270);
  EXPECT_DOUBLE_EQ(a.pitch_deg, 10);
  EXPECT_DOUBLE_EQ(a.roll_deg, 20);
}

TEST(MountedAttitude, YawAddsToHeadingAndAMountingAtEnuIsItsOwnAttitude) {
  const Attitude yawed = mounted_attitude({30, 0, 0}, {90, 0, 0});
  EXPECT_NEAR(yawed.heading_deg, 120, 1e-12);
  EXPECT_NEAR(yawed.pitch_deg, 0, 1e-12);
  const Attitude at_enu = mounted_attitude({0, 0, 0}, {45, 5, -30});
  EXPECT_NEAR(at_enu.heading_deg, 45, 1e-12);
  EXPECT_NEAR(at_enu.pitch_deg, 5, 1e-12);
  EXPECT_NEAR(at_enu.roll_deg, -30, 1e-12);
  // A table heading turns the mounted unit about the vertical: its pitch and roll stay.
  const Attitude turned = mounted_attitude({200, 0, 0}, {45, 5, -30});
  EXPECT_NEAR(turned.heading_deg, 245, 1e-12);
  EXPECT_NEAR(turned.pitch_deg, 5, 1e-12);
  EXPECT_NEAR(turned.roll_deg, -30, 1e-12);
}

TEST(MountedAttitude, ATableRolledUnderAYawedUnitPitchesIt) {
  // The table rolls 90 deg about its y axis; a unit yawed 90 deg on it has its x axis where the
  // table's y was (heading of body y is clockwise): the roll becomes the unit's pitch.
  const Attitude a = mounted_attitude({0, 0, 90}, {90, 0, 0});
  EXPECT_NEAR(std::abs(a.pitch_deg), 90, 1e-9);
}

}  // namespace
}  // namespace hilt::procedures
