#pragma once
// The one rule for how a NAV frame's cycle counter follows the previous one (ICD RINS-SER-1: +1
// per cycle, wrapping at 2^32), used live (LinkPump's UnitRestartRule) and on captures
// (estimation's series): docs/rins-link.md "Counter continuity".
//  - forward by 1: the next frame; forward by more (up to 2^31): frames were lost (a gap);
//  - backwards or repeated: a stale or corrupted frame, dropped -- unless the frames after it
//    follow on from it: then the unit restarted (its counter began again). A restart is told
//    from one bad frame by kRestartConfirm frames in a row that continue the new count; the
//    frames until then are reported stale, and kRestart comes with the last of them.
// A restart whose new counter happens to be ahead of the old one looks like a gap.
#include <cstdint>

namespace hilt::rins_io {

enum class CounterStep { kFirst, kNext, kGap, kStale, kRestart };

class CounterContinuity {
 public:
  static constexpr int kRestartConfirm = 3;

  CounterStep step(std::uint32_t counter) noexcept;
  // The counter of the frame accepted last (kFirst, kNext, kGap, kRestart).
  std::uint32_t last() const noexcept { return last_; }
  // After kRestart: the counter before the restart and the first counter after it.
  std::uint32_t restart_before() const noexcept { return restart_before_; }
  std::uint32_t restart_first() const noexcept { return restart_first_; }

 private:
  bool started_ = false;
  std::uint32_t last_ = 0;
  int candidate_run_ = 0;  // frames that follow on from a backwards counter (0: no candidate)
  std::uint32_t candidate_first_ = 0, candidate_last_ = 0;
  std::uint32_t restart_before_ = 0, restart_first_ = 0;
};

}  // namespace hilt::rins_io
