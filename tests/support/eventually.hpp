#pragma once
// Waiting in tests: poll a condition with a deadline instead of sleeping a fixed time, so a test
// waits as long as the thing it waits for takes, and no longer.
//
//   ASSERT_TRUE(eventually([&] { return table.axis(2).rate_dps == 0; })) << "the axis kept moving";
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <thread>

namespace hilt::testing {

// Calls `condition` until it returns true or `timeout` has passed (it is called at least once,
// and once more at the deadline). The result says how long it waited when it failed.
template <class Condition>
::testing::AssertionResult eventually(
    Condition&& condition, std::chrono::milliseconds timeout = std::chrono::seconds(5),
    std::chrono::milliseconds poll_interval = std::chrono::milliseconds(5)) {
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + timeout;
  while (true) {
    if (condition()) return ::testing::AssertionSuccess();
    const auto now = Clock::now();
    if (now >= deadline) {
      return ::testing::AssertionFailure()
             << "the condition did not hold within " << timeout.count() << " ms";
    }
    std::this_thread::sleep_for(std::min<Clock::duration>(poll_interval, deadline - now));
  }
}

}  // namespace hilt::testing
