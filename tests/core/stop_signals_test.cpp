// The one signal mechanism: real SIGINT/SIGTERM raised in this process set the flag (and nothing
// else), the one name table names them, and the previous handlers come back at scope exit.
#include "core/stop_signals.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <csignal>

namespace hilt {
namespace {

using ::testing::HasSubstr;

std::atomic<int> g_previous_handler_saw{0};
extern "C" void previous_handler(int number) { g_previous_handler_saw = number; }

TEST(SignalNames, OneTableForEveryCaller) {
  EXPECT_EQ(signal_name(SIGINT), "SIGINT");
  EXPECT_EQ(signal_name(SIGTERM), "SIGTERM");
  EXPECT_EQ(signal_name(SIGPIPE), "SIGPIPE");
  EXPECT_EQ(signal_name(SIGKILL), "SIGKILL");
  EXPECT_EQ(signal_name(12345), "signal 12345");
  EXPECT_EQ(interrupted_by(SIGTERM), "interrupted by SIGTERM");
}

TEST(ScopedStopSignals, SigintAndSigtermSetTheFlagAndThrowIfRequestedNamesThem) {
  for (int number : {SIGINT, SIGTERM}) {
    ScopedStopSignals signals;
    EXPECT_FALSE(signals.requested());
    EXPECT_NO_THROW(signals.throw_if_requested());
    std::raise(number);  // the handler runs before raise returns (same thread)
    EXPECT_TRUE(signals.requested());
    EXPECT_EQ(signals.signal(), number);
    EXPECT_EQ(signals.received().load(), number);
    try {
      signals.throw_if_requested();
      FAIL() << "no Interrupted";
    } catch (const Interrupted& e) {
      EXPECT_THAT(e.what(), HasSubstr(interrupted_by(number)));
    }
  }
}

TEST(ScopedStopSignals, TheFirstSignalCountsAndRequestActsLikeOne) {
  ScopedStopSignals signals;
  signals.request(SIGTERM);
  std::raise(SIGINT);
  EXPECT_EQ(signals.signal(), SIGTERM);
}

TEST(ScopedStopSignals, PreviousHandlersComeBackAndSigpipeIsIgnoredMeanwhile) {
  struct sigaction mine {
  }, old_int{}, pipe_before{}, pipe_after{};
  sigaction(SIGPIPE, nullptr, &pipe_before);
  mine.sa_handler = previous_handler;
  sigemptyset(&mine.sa_mask);
  ASSERT_EQ(sigaction(SIGINT, &mine, &old_int), 0);
  {
    ScopedStopSignals signals;
    struct sigaction now {};
    sigaction(SIGPIPE, nullptr, &now);
    EXPECT_EQ(now.sa_handler, SIG_IGN);
    std::raise(SIGPIPE);  // ignored: the process lives on
    std::raise(SIGINT);
    EXPECT_EQ(g_previous_handler_saw.load(), 0);
    EXPECT_EQ(signals.signal(), SIGINT);
  }
  sigaction(SIGPIPE, nullptr, &pipe_after);
  EXPECT_EQ(pipe_after.sa_handler, pipe_before.sa_handler);
  std::raise(SIGINT);
  EXPECT_EQ(g_previous_handler_saw.load(), SIGINT);
  sigaction(SIGINT, &old_int, nullptr);
}

}  // namespace
}  // namespace hilt
