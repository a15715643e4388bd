#pragma once
// SIGINT and SIGTERM for a command's lifetime: the handler only records the signal; the command
// sees it at its next poll and ends cleanly (turntable stopped and disabled, STOP to the unit,
// files closed, the run recorded). SIGPIPE is ignored so that a link whose peer is gone gives an
// error on write instead of killing the process. The previous handlers come back at scope exit.
#include <atomic>
#include <csignal>

namespace hilt {

struct StopSignalOptions {
  // A second Ctrl-C kills at once (SA_RESETHAND); otherwise it is ignored while the first is
  // being handled.
  bool second_signal_kills = false;
};

class ScopedStopSignals {
 public:
  explicit ScopedStopSignals(StopSignalOptions options = {});
  ~ScopedStopSignals();
  ScopedStopSignals(const ScopedStopSignals&) = delete;
  ScopedStopSignals& operator=(const ScopedStopSignals&) = delete;

  // The signal number received, 0 while none.
  const std::atomic<int>& received() const noexcept;
  int signal() const noexcept { return received().load(); }

 private:
  struct sigaction old_int_ {
  }, old_term_{}, old_pipe_{};
};

}  // namespace hilt
