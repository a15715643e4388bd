#include "turntable/in_position.hpp"

#include <cmath>

#include "core/angles.hpp"
#include "turntable/faults.hpp"

namespace hilt::turntable {

namespace {
// Clock times are sums of poll intervals: a dwell of 0.1 s over two 0.05 s polls may add up to
// 0.0999999999.
constexpr double kClockRoundingS = 1e-9;
}  // namespace

InPositionTracker::InPositionTracker(const AxisTargets& targets_deg, InPositionRule rule) noexcept
    : targets_deg_(targets_deg), rule_(rule) {}

bool InPositionTracker::satisfied_by(const TurntableStatus& status) const noexcept {
  for (int k = 0; k < kAxisCount; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const AxisStatus& axis = status.axes[i];
    if (!(std::abs(axis.rate_dps) <= rule_.rest_rate_dps)) return false;
    if (std::isnan(targets_deg_[i])) continue;
    if (rule_.controller_done && !axis.in_position) return false;
    if (!(std::abs(wrap_180(axis.position_deg - targets_deg_[i])) <= rule_.tolerance_deg))
      return false;
  }
  return true;
}

bool InPositionTracker::update(const TurntableStatus& status, double now_s) noexcept {
  if (done_) return true;
  if (!satisfied_by(status)) {
    holding_ = false;
    return false;
  }
  if (!holding_) {
    holding_ = true;
    holding_since_s_ = now_s;
  }
  done_ = now_s - holding_since_s_ >= rule_.dwell_s - kClockRoundingS;
  return done_;
}

bool wait_in_position(Turntable& table, Clock& clock, const AxisTargets& targets_deg,
                      double timeout_s, const InPositionWait& options) {
  InPositionTracker tracker(targets_deg, table.done_rule(options.rule));
  return wait_until(
      clock,
      [&] {
        const TurntableStatus status = table.status();
        if (options.on_status) options.on_status(status);
        check_no_fault(status, "wait in position");
        return tracker.update(status, clock.now_s());
      },
      timeout_s, options.poll_s);
}

}  // namespace hilt::turntable
