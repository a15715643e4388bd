#pragma once
// SIGINT and SIGTERM during a run: the handler only records the signal; the step engine sees it at
// its next poll and aborts the run cleanly (turntable stopped and disabled, STOP to the unit, the
// run recorded as aborted). A second Ctrl-C while the abort is in progress is ignored.
#include <atomic>
#include <csignal>

namespace hilt::harness::run {

class ScopedStopSignals {
 public:
  ScopedStopSignals();
  ~ScopedStopSignals();  // restores the previous handlers
  ScopedStopSignals(const ScopedStopSignals&) = delete;
  ScopedStopSignals& operator=(const ScopedStopSignals&) = delete;

  // The signal number received, 0 while none.
  const std::atomic<int>& received() const noexcept;

 private:
  struct sigaction old_int_ {
  }, old_term_{}, old_pipe_{};
};

}  // namespace hilt::harness::run
