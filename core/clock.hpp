#pragma once
// Time as part of the rig. On hardware this is the steady clock and a wait is real;
// in the in-process simulated rig, waiting *is* advancing the world, so the same procedure code
// runs in virtual time. Waits are for events with a timeout in rig time, so one procedure works at
// any time scale: poll the condition, sleep_for a short interval, give up at the deadline.
#include <chrono>
#include <thread>

namespace hilt {

class Clock {
 public:
  virtual ~Clock() = default;
  // Seconds since an arbitrary epoch of this clock.
  virtual double now_s() = 0;
  // Lets `seconds` of rig time pass (on a simulated rig: steps the world and delivers its frames).
  virtual void sleep_for(double seconds) = 0;
};

class SteadyClock final : public Clock {
 public:
  double now_s() override {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
  void sleep_for(double seconds) override {
    if (seconds > 0) std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  }
};

// Polls `done` every `poll_s` of rig time until it returns true (true) or `timeout_s` passes
// (false).
template <class Predicate>
bool wait_until(Clock& clock, Predicate done, double timeout_s, double poll_s = 0.05) {
  const double deadline = clock.now_s() + timeout_s;
  while (!done()) {
    if (clock.now_s() >= deadline) return false;
    clock.sleep_for(poll_s);
  }
  return true;
}

}  // namespace hilt
