// SafeStopGuard, the one stop guard, stops and disables on every exit path and then runs its
// owner's stop (the signals themselves are core/stop_signals.hpp's, tested in tests/core).
#include "turntable/safe_stop.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/clock.hpp"
#include "turntable/sim/sim_turntable.hpp"

namespace hilt::turntable {
using namespace hilt::turntable_sim;  // the simulated controllers these tests drive
namespace {

// Records the calls a guard makes (the part under test is the guard, not a backend).
class CountingTable final : public Turntable {
 public:
  void connect() override {}
  Identity identify() override { return {}; }
  void enable() override { enabled = true; }
  void disable() noexcept override {
    enabled = false;
    ++disables;
  }
  void move_to(Axis, double, double, double) override {}
  void move_axes(const std::array<double, 3>&, const std::array<double, 3>&,
                 const std::array<double, 3>&) override {}
  void set_rate(Axis, double, double) override {}
  void stop_all() noexcept override { ++stops; }
  void clear_fault() override {}
  TurntableStatus status() override { return {}; }
  bool enabled = false;
  int stops = 0;
  int disables = 0;
};

TEST(SafeStopGuard, StopsAndDisablesAtTheEndOfScope) {
  CountingTable t;
  t.enable();
  { SafeStopGuard guard(t); }
  EXPECT_EQ(t.stops, 1);
  EXPECT_EQ(t.disables, 1);
  EXPECT_FALSE(t.enabled);
}

TEST(SafeStopGuard, StopsWhenAnExceptionLeavesTheScope) {
  CountingTable t;
  t.enable();
  try {
    SafeStopGuard guard(t);
    throw Error("boom");
  } catch (const Error&) {
  }
  EXPECT_EQ(t.stops, 1);
  EXPECT_FALSE(t.enabled);
}

TEST(SafeStopGuard, StopNowIsIdempotentAndReleaseLeavesTheTable) {
  CountingTable t;
  {
    SafeStopGuard guard(t);
    guard.stop_now("fault");
    guard.stop_now("again");
  }
  EXPECT_EQ(t.stops, 1);
  EXPECT_EQ(t.disables, 1);
  t.enable();
  {
    SafeStopGuard guard(t);
    guard.release();
  }
  EXPECT_EQ(t.stops, 1);
  EXPECT_TRUE(t.enabled);
}

TEST(SafeStopGuard, RealSimTableIsAtRestAfterAnException) {
  SteadyClock clock;
  StationLimits l;
  l.axes = {AxisLimits{60, 100}, AxisLimits{60, 100}, AxisLimits{60, 100}};
  SimTurntable tt(clock, l, 0.0);
  try {
    SafeStopGuard guard(tt);
    tt.enable();
    tt.set_rate(Axis::kOuter, 30, 100);
    throw Error("procedure failed");
  } catch (const Error&) {
  }
  EXPECT_FALSE(tt.enabled());
  clock.sleep_for(0.35);  // 30 deg/s at 100 deg/s^2 stops in 0.3 s
  EXPECT_EQ(tt.status().axes[0].rate_dps, 0);
}

TEST(SafeStopGuard, RunsTheOwnersStopAfterTheTablesOnceAndSurvivesItsFailure) {
  CountingTable t;
  std::vector<std::string> order;
  {
    SafeStopGuard guard(t, "run", [&] {
      order.push_back(t.stops == 1 && t.disables == 1 ? "after the table" : "too early");
      throw Error("unit link lost");  // logged; the guard is noexcept
    });
    guard.stop_now("abort");
    guard.stop_now("again");
  }
  EXPECT_EQ(order, std::vector<std::string>{"after the table"});
  EXPECT_EQ(t.stops, 1);
}

}  // namespace
}  // namespace hilt::turntable
