#pragma once
// The one place that decides that the unit restarted (docs/rins-link.md, "Unit restarts"), fed by
// both sources: the link's own word (the Modbus unit link sees the boot id change) and the NAV
// counters beginning again (CounterContinuity, the serial stream's only sign). Whichever comes
// first decides; the counters of the stream after a restart the link reported start afresh, so the
// same restart is never decided twice. LinkPump applies it to every stream it carries, and the
// estimators' series to a capture file's counters (estimation/series.cpp: bytes only).
#include <cstdint>
#include <string>

#include "rins_io/counter_continuity.hpp"

namespace hilt::rins_io {

class UnitRestartRule {
 public:
  // The link reported a restart: the next NAV frame starts a new count.
  void on_link_restart() noexcept { continuity_ = {}; }
  // A NAV frame's cycle counter, in stream order: kRestart when the counters show a restart.
  CounterStep on_counter(std::uint32_t counter) noexcept { return continuity_.step(counter); }
  // After kRestart, for the event: "cycle counter began again after counter 30123 (unit time
  // 150.615 s), counting again from 0".
  std::string describe_counter_restart() const;
  // After kRestart: the counter before the restart and the first counter after it.
  std::uint32_t restart_before() const noexcept { return continuity_.restart_before(); }
  std::uint32_t restart_first() const noexcept { return continuity_.restart_first(); }

 private:
  CounterContinuity continuity_;
};

}  // namespace hilt::rins_io
