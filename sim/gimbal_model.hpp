#pragma once
// The unit's two gimbals (inner and outer motor axes) and the rotation scheme of ICD RINS-SER-1:
//   1. inner +360 then -360 at the inner rate, repeated for the cycles;
//   2. outer +angle at the outer rate;
//   3. as step 1;
//   4. outer -angle, back to the start status.
// Moves are trapezoidal (inner 50 deg/s^2, outer 100 deg/s^2) and follow without dwell, so a
// turn-round passes through zero rate. STOP decelerates both axes, then returns each the shortest
// way to encoder zero (at the last scheme's inner and outer rates) and holds.
// Angles are the true gimbal angles, unwrapped degrees (the encoders wrap them).
#include <vector>

#include "sim/axis_profile.hpp"

namespace hilt::sim {

struct SchemeParams {
  double inner_rate_dps = 6.0;
  int inner_cycles = 4;
  double outer_rate_dps = 30.0;
  double outer_angle_deg = 180.0;
};

class GimbalModel {
 public:
  static constexpr double kInnerAccelDps2 = 50.0;
  static constexpr double kOuterAccelDps2 = 100.0;

  // Plans the whole scheme from t_s on, starting from the present angles (encoder zero when the
  // unit is in its start status). Returns the time the scheme ends.
  double start_scheme(const SchemeParams& params, double t_s);
  // Decelerates, returns to encoder zero the shortest way and holds; ends any scheme.
  void stop(double t_s);

  int step(double t_s) const noexcept;  // 0 idle, 1..4 while the scheme runs
  // True while either gimbal has a non-zero rate or acceleration (also at a turn-round).
  bool moving(double t_s) const noexcept;
  // True until the scheme or the return to zero has finished.
  bool busy(double t_s) const noexcept;
  double scheme_end_s() const noexcept { return scheme_end_s_; }

  const AxisProfile& inner() const noexcept { return inner_; }
  const AxisProfile& outer() const noexcept { return outer_; }
  bool at_rest_during(double t0_s, double t1_s) const noexcept;
  double next_breakpoint_after(double t_s) const noexcept;
  void forget_before(double t_s);

 private:
  AxisProfile inner_{0.0};
  AxisProfile outer_{0.0};
  SchemeParams last_params_{};
  struct StepStart {
    double t_s;
    int step;
  };
  std::vector<StepStart> steps_;  // of the present scheme, in time order
  double scheme_start_s_ = 0.0;
  double scheme_end_s_ = -1.0;  // < start when no scheme is planned
  double busy_until_s_ = -1.0;
};

}  // namespace hilt::sim
