#include "rins_io/counter_continuity.hpp"

namespace hilt::rins_io {

CounterStep CounterContinuity::step(std::uint32_t counter) noexcept {
  if (!started_) {
    started_ = true;
    last_ = counter;
    return CounterStep::kFirst;
  }
  const auto delta = static_cast<std::int32_t>(counter - last_);
  if (delta > 0) {  // the stream as it was: whatever looked like a restart was bad frames
    candidate_run_ = 0;
    last_ = counter;
    return delta == 1 ? CounterStep::kNext : CounterStep::kGap;
  }
  if (candidate_run_ > 0 && counter == candidate_last_ + 1) {
    candidate_last_ = counter;
    if (++candidate_run_ > kRestartConfirm) {
      restart_before_ = last_;
      restart_first_ = candidate_first_;
      candidate_run_ = 0;
      last_ = counter;
      return CounterStep::kRestart;
    }
    return CounterStep::kStale;
  }
  candidate_run_ = 1;
  candidate_first_ = candidate_last_ = counter;
  return CounterStep::kStale;
}

}  // namespace hilt::rins_io
