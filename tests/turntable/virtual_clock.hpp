#pragma once
// Test helpers of the turntable tests that run the simulated table in virtual time.
#include "core/clock.hpp"
#include "turntable/limits.hpp"

namespace hilt::turntable::testing {

// A virtual clock: sleeping advances time instantly (what the in-process rig's clock does).
class VirtualClock final : public Clock {
 public:
  double now_s() override { return t_; }
  void sleep_for(double s) override { t_ += s; }

 private:
  double t_ = 0;
};

// 60 deg/s and 100 deg/s^2 on every axis: tighter than the TT-MB-1 table, like a station's.
inline StationLimits limits_60() {
  StationLimits l;
  l.axes = {AxisLimits{60, 100}, AxisLimits{60, 100}, AxisLimits{60, 100}};
  return l;
}

}  // namespace hilt::turntable::testing
