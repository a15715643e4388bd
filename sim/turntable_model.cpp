#include "sim/turntable_model.hpp"

#include <cmath>
#include <string>

#include "core/angles.hpp"
#include "core/error.hpp"
#include "sim/rotations.hpp"

namespace hilt::sim {
namespace {
const char* axis_name(int axis) {
  switch (axis) {
    case TurntableModel::kOuter:
      return "outer";
    case TurntableModel::kMiddle:
      return "middle";
    default:
      return "inner";
  }
}
}  // namespace

std::array<AxisLimits, 3> TurntableModel::reference_limits() {
  return {AxisLimits{400.0, 500.0}, AxisLimits{300.0, 300.0}, AxisLimits{500.0, 1000.0}};
}

TurntableModel::TurntableModel(std::array<AxisLimits, 3> limits, double table_zero_azimuth_deg)
    : limits_(limits), zero_azimuth_deg_(table_zero_azimuth_deg) {
  if (!std::isfinite(table_zero_azimuth_deg)) {
    throw InputError("turntable: table zero azimuth is not finite");
  }
  for (int k = 0; k < kAxes; ++k) {
    if (!(limits_[k].max_rate_dps > 0) || !(limits_[k].max_accel_dps2 > 0)) {
      throw InputError(std::string("turntable: ") + axis_name(k) + " axis limits must be positive");
    }
    last_accel_dps2_[k] = limits_[k].max_accel_dps2;
  }
}

void TurntableModel::check_axis(int axis, const char* what) const {
  if (axis < 0 || axis >= kAxes) {
    throw InputError(std::string("turntable: ") + what + ": axis " + std::to_string(axis) +
                     " does not exist (0 outer, 1 middle, 2 inner)");
  }
}

void TurntableModel::check_motion(int axis, double rate_dps, double accel_dps2,
                                  const char* what) const {
  const AxisLimits& lim = limits_[axis];
  if (!std::isfinite(rate_dps) || std::abs(rate_dps) > lim.max_rate_dps) {
    throw InputError(std::string("turntable: ") + what + ": " + axis_name(axis) + " axis rate " +
                     std::to_string(rate_dps) + " deg/s beyond the limit " +
                     std::to_string(lim.max_rate_dps));
  }
  if (!(accel_dps2 > 0) || accel_dps2 > lim.max_accel_dps2) {
    throw InputError(std::string("turntable: ") + what + ": " + axis_name(axis) +
                     " axis acceleration " + std::to_string(accel_dps2) + " deg/s^2 not in (0, " +
                     std::to_string(lim.max_accel_dps2) + "]");
  }
}

void TurntableModel::move_to(int axis, double target_deg, double max_rate_dps, double accel_dps2,
                             double t_s) {
  check_axis(axis, "move");
  if (!std::isfinite(target_deg)) {
    throw InputError(std::string("turntable: move: ") + axis_name(axis) +
                     " axis target is not finite");
  }
  check_motion(axis, max_rate_dps, accel_dps2, "move");
  if (!(max_rate_dps > 0)) {
    throw InputError(std::string("turntable: move: ") + axis_name(axis) +
                     " axis maximum rate must be positive");
  }
  AxisProfile& p = profiles_[axis];
  const double target = wrap_360(target_deg);
  // Where the axis comes to rest if it is moving now decides the shortest way.
  AxisProfile probe = p;
  probe.stop(t_s, accel_dps2);
  const double rest_deg = probe.segments().back().angle_deg;
  double delta = wrap_180(target - wrap_360(rest_deg));
  if (delta == -180.0) delta = 180.0;
  const double start_deg = p.at(t_s).angle_deg;
  p.move_by(t_s, rest_deg + delta - start_deg, max_rate_dps, accel_dps2);
  modes_[axis] = AxisMode::kPosition;
  targets_deg_[axis] = target;
  last_accel_dps2_[axis] = accel_dps2;
}

void TurntableModel::set_rate(int axis, double rate_dps, double accel_dps2, double t_s) {
  check_axis(axis, "rate");
  check_motion(axis, rate_dps, accel_dps2, "rate");
  profiles_[axis].set_rate(t_s, rate_dps, accel_dps2);
  modes_[axis] = AxisMode::kRate;
  last_accel_dps2_[axis] = accel_dps2;
}

void TurntableModel::stop_all(double t_s) {
  for (int k = 0; k < kAxes; ++k) {
    profiles_[k].stop(t_s, last_accel_dps2_[k]);
    modes_[k] = AxisMode::kPosition;
    targets_deg_[k] = wrap_360(profiles_[k].segments().back().angle_deg);
  }
}

ProfileSample TurntableModel::sample(int axis, double t_s) const {
  check_axis(axis, "sample");
  return profiles_[axis].at(t_s);
}

AxisState TurntableModel::axis(int axis, double t_s) const {
  check_axis(axis, "state");
  const AxisProfile& p = profiles_[axis];
  const ProfileSample s = p.at(t_s);
  const bool moving = s.rate_dps != 0.0 || t_s < p.end_of_motion_s();
  const double angle = wrap_360(s.angle_deg);
  const bool in_position = modes_[axis] == AxisMode::kPosition && !moving &&
                           std::abs(wrap_180(angle - targets_deg_[axis])) <= kInPositionWindowDeg;
  return {angle, s.rate_dps, modes_[axis], in_position, moving, targets_deg_[axis]};
}

bool TurntableModel::any_moving(double t_s) const {
  for (int k = 0; k < kAxes; ++k) {
    if (axis(k, t_s).moving) return true;
  }
  return false;
}

bool TurntableModel::all_in_position(double t_s) const {
  for (int k = 0; k < kAxes; ++k) {
    if (!axis(k, t_s).in_position) return false;
  }
  return true;
}

bool TurntableModel::at_rest_during(double t0_s, double t1_s) const noexcept {
  for (const AxisProfile& p : profiles_) {
    if (!p.at_rest_during(t0_s, t1_s)) return false;
  }
  return true;
}

double TurntableModel::next_breakpoint_after(double t_s) const noexcept {
  double next = profiles_[0].next_breakpoint_after(t_s);
  for (int k = 1; k < kAxes; ++k) next = std::min(next, profiles_[k].next_breakpoint_after(t_s));
  return next;
}

Eigen::Matrix3d TurntableModel::C_b_n(double t_s) const {
  const double heading = (zero_azimuth_deg_ + profiles_[kOuter].at(t_s).angle_deg) * kDegToRad;
  const double pitch = profiles_[kMiddle].at(t_s).angle_deg * kDegToRad;
  const double roll = profiles_[kInner].at(t_s).angle_deg * kDegToRad;
  return active_z(-heading) * active_x(pitch) * active_y(roll);
}

Eigen::Vector3d TurntableModel::w_nb_b(double t_s) const {
  const double pitch = profiles_[kMiddle].at(t_s).angle_deg * kDegToRad;
  const double roll = profiles_[kInner].at(t_s).angle_deg * kDegToRad;
  const double heading_rate = profiles_[kOuter].at(t_s).rate_dps * kDegToRad;
  const double pitch_rate = profiles_[kMiddle].at(t_s).rate_dps * kDegToRad;
  const double roll_rate = profiles_[kInner].at(t_s).rate_dps * kDegToRad;
  // Each gimbal's rate expressed in the body frame that it carries (clockwise heading = -z).
  const Eigen::Matrix3d roll_T = active_y(roll).transpose();
  return roll_T * (active_x(pitch).transpose() * Eigen::Vector3d(0, 0, -heading_rate)) +
         roll_T * Eigen::Vector3d(pitch_rate, 0, 0) + Eigen::Vector3d(0, roll_rate, 0);
}

void TurntableModel::forget_before(double t_s) {
  for (AxisProfile& p : profiles_) p.forget_before(t_s);
}

}  // namespace hilt::sim
