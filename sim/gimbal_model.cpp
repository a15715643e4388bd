#include "sim/gimbal_model.hpp"

#include <algorithm>
#include <cmath>

#include "core/angles.hpp"
#include "sim/rotations.hpp"

namespace hilt::sim {

double GimbalModel::start_scheme(const SchemeParams& params, double t_s) {
  last_params_ = params;
  // Both axes are at rest in the start status; anchor the plan at t_s.
  inner_.move_by(t_s, 0.0, params.inner_rate_dps, kInnerAccelDps2);
  outer_.move_by(t_s, 0.0, params.outer_rate_dps, kOuterAccelDps2);
  steps_.clear();
  scheme_start_s_ = t_s;
  double t = t_s;
  auto inner_step = [&](int step) {
    steps_.push_back({t, step});
    for (int c = 0; c < params.inner_cycles; ++c) {
      inner_.append_move(+360.0, params.inner_rate_dps, kInnerAccelDps2);
      t = inner_.append_move(-360.0, params.inner_rate_dps, kInnerAccelDps2);
    }
    outer_.move_by(t, 0.0, params.outer_rate_dps, kOuterAccelDps2);  // outer holds meanwhile
  };
  auto outer_step = [&](int step, double angle_deg) {
    steps_.push_back({t, step});
    t = outer_.append_move(angle_deg, params.outer_rate_dps, kOuterAccelDps2);
    inner_.move_by(t, 0.0, params.inner_rate_dps, kInnerAccelDps2);
  };
  inner_step(1);
  outer_step(2, +params.outer_angle_deg);
  inner_step(3);
  outer_step(4, -params.outer_angle_deg);
  scheme_end_s_ = t;
  busy_until_s_ = t;
  return t;
}

void GimbalModel::stop(double t_s) {
  steps_.clear();
  scheme_end_s_ = -1.0;
  auto back_to_zero = [&](AxisProfile& axis, double rate_dps, double accel_dps2) {
    axis.stop(t_s, accel_dps2);
    const ProfileSegment rest = axis.segments().back();
    double delta = -wrap_180(rest.angle_deg);
    if (delta == 180.0) delta = -180.0;
    return axis.append_move(delta, rate_dps, accel_dps2);
  };
  const double t_inner = back_to_zero(inner_, last_params_.inner_rate_dps, kInnerAccelDps2);
  const double t_outer = back_to_zero(outer_, last_params_.outer_rate_dps, kOuterAccelDps2);
  busy_until_s_ = std::max(t_inner, t_outer);
}

int GimbalModel::step(double t_s) const noexcept {
  if (steps_.empty() || t_s < scheme_start_s_ || t_s >= scheme_end_s_) return 0;
  int step = 0;
  for (const StepStart& s : steps_) {
    if (s.t_s <= t_s) step = s.step;
  }
  return step;
}

bool GimbalModel::moving(double t_s) const noexcept {
  const ProfileSample i = inner_.at(t_s), o = outer_.at(t_s);
  return i.rate_dps != 0.0 || i.accel_dps2 != 0.0 || o.rate_dps != 0.0 || o.accel_dps2 != 0.0;
}

bool GimbalModel::busy(double t_s) const noexcept { return t_s < busy_until_s_; }

bool GimbalModel::at_rest_during(double t0_s, double t1_s) const noexcept {
  return inner_.at_rest_during(t0_s, t1_s) && outer_.at_rest_during(t0_s, t1_s);
}

double GimbalModel::next_breakpoint_after(double t_s) const noexcept {
  return std::min(inner_.next_breakpoint_after(t_s), outer_.next_breakpoint_after(t_s));
}

void GimbalModel::forget_before(double t_s) {
  inner_.forget_before(t_s);
  outer_.forget_before(t_s);
}

}  // namespace hilt::sim
