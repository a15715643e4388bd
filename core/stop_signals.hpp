#pragma once
// SIGINT and SIGTERM for a command's lifetime: hilt's one signal mechanism (sigaction; nothing else
// in hilt installs a handler). The handler only records the signal in a lock-free atomic (all a
// handler may safely do); the command sees it at its next poll and ends cleanly: turntable stopped
// and disabled (SafeStopGuard), STOP to the unit, files closed, the run recorded. SIGPIPE is
// ignored so that a link whose peer is gone gives an error on write instead of killing the
// process. The previous handlers come back at scope exit. One instance at a time per process.
#include <atomic>
#include <csignal>
#include <string>

#include "core/error.hpp"

namespace hilt {

// The one table of signal names: "SIGINT", "SIGTERM", ... (libc's abbreviations), "signal N" for
// a number libc does not know.
std::string signal_name(int number);
// The one wording of a stop by signal: "interrupted by SIGINT".
std::string interrupted_by(int number);

// Thrown by ScopedStopSignals::throw_if_requested(): the command was interrupted by a signal.
class Interrupted : public Error {
 public:
  using Error::Error;
};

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

  // The signal number received, 0 while none (the first one counts).
  const std::atomic<int>& received() const noexcept;
  int signal() const noexcept { return received().load(); }
  bool requested() const noexcept { return signal() != 0; }
  // Throws Interrupted(interrupted_by(signal())) once a signal has come.
  void throw_if_requested() const;
  // Records a stop request as the signal would (tests; a watchdog in the harness).
  void request(int number) noexcept;

 private:
  struct sigaction old_int_ {
  }, old_term_{}, old_pipe_{};
};

}  // namespace hilt
