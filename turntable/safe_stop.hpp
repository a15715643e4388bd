#pragma once
// Nothing is left moving (on every exit path, whatever ended the run). SafeStopGuard is the one
// stop guard: it stops all axes and disables remote control when it goes out of scope, on every
// path (normal end, error, exception), and then runs the owner's own stop (the engine sends STOP to
// the unit). Signals are core/stop_signals.hpp's: poll them in every wait loop and unwind; the
// guard does the rest.
#include <functional>
#include <string>

#include "turntable/turntable.hpp"

namespace hilt::turntable {

class SafeStopGuard {
 public:
  // `also_stop` runs after the table's stop and disable (exceptions from it are logged).
  explicit SafeStopGuard(Turntable& table, std::string context = "run",
                         std::function<void()> also_stop = {}) noexcept;
  // Stops and disables unless released; logs why (end of run, or an exception in flight).
  ~SafeStopGuard();
  SafeStopGuard(const SafeStopGuard&) = delete;
  SafeStopGuard& operator=(const SafeStopGuard&) = delete;

  // Stop and disable now with a reason (idempotent; the destructor then does nothing more).
  void stop_now(const std::string& reason) noexcept;
  // Leave the table as it is (a command meant to leave it holding); logged.
  void release() noexcept;

 private:
  Turntable& table_;
  std::string context_;
  std::function<void()> also_stop_;
  int exceptions_at_start_;
  bool done_ = false;
};

}  // namespace hilt::turntable
