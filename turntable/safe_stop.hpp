#pragma once
// Nothing is left moving (design idea 6). SafeStopGuard stops all axes and disables remote
// control when it goes out of scope, on every path: normal end, error, exception. StopSignals
// turns SIGINT/SIGTERM into an immediate stop of the table plus a flag the harness checks.
#include <atomic>
#include <functional>
#include <memory>
#include <string>

#include "core/error.hpp"
#include "turntable/turntable.hpp"

namespace hilt::turntable {

class SafeStopGuard {
 public:
  explicit SafeStopGuard(Turntable& table, std::string context = "run") noexcept;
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
  int exceptions_at_start_;
  bool done_ = false;
};

// "SIGINT", "SIGTERM", else strsignal's text.
std::string signal_name(int number);

// Raised by StopSignals::throw_if_requested(): the run was interrupted by a signal.
class Interrupted : public Error {
 public:
  using Error::Error;
};

// Catches SIGINT and SIGTERM (Boost.Asio signal_set on its own thread) for as long as it lives.
// On a signal: logs it, runs the callback (e.g. table.stop_all(), which is thread-safe on the
// Modbus backend) and sets the flag; the harness polls requested() / throw_if_requested() in its
// loops and unwinds, and its SafeStopGuard disables the table.
class StopSignals {
 public:
  explicit StopSignals(std::function<void(int signal_number)> on_signal = {});
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  bool requested() const noexcept;
  int signal_number() const noexcept;  // 0 when none
  void throw_if_requested() const;     // Interrupted("interrupted by SIGINT")
  // Marks a stop request as if a signal had arrived (tests, a watchdog in the harness).
  void request(int signal_number) noexcept;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hilt::turntable
