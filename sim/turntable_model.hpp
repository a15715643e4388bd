#pragma once
// The three-axis turntable of ICD TT-MB-1 as exact piecewise-analytic motion: trapezoidal
// position moves, rate mode, stop, in-position window, and the attitude of the mounting plate
// (the body frame of a mounted unit) in East-North-Up.
//
// Geometry (TT-MB-1; docs/simulator.md): with all axes at 0 the plate is level and body y points
// along the table's zero azimuth. Axis 0 outer (azimuth) turns about the vertical, positive
// clockwise seen from above; axis 1 middle (pitch) about body x, positive raises body y; axis 2
// inner (roll) about body y, right-handed. So
//   C_b^n = Rz(-(zero_az + outer)) * Rx(middle) * Ry(inner)   (active rotations)
// and the heading of body y is zero_az + outer when middle = inner = 0.
//
// Not thread-safe: the owner (sim::World, or the process around it) serialises access.
#include <Eigen/Core>
#include <array>

#include "sim/axis_profile.hpp"

namespace hilt::sim {

struct AxisLimits {
  double max_rate_dps;
  double max_accel_dps2;
};

enum class AxisMode { kPosition, kRate };

struct AxisState {
  double angle_deg;  // [0, 360)
  double rate_dps;
  AxisMode mode;
  bool in_position;   // position mode, within kInPositionWindowDeg of the target and at rest
  bool moving;        // rate non-zero or a planned motion not finished
  double target_deg;  // last position target in [0, 360) (position mode)
};

class TurntableModel {
 public:
  static constexpr int kAxes = 3;
  static constexpr int kOuter = 0, kMiddle = 1, kInner = 2;
  static constexpr double kInPositionWindowDeg = 0.0005;

  // TT-MB-1 limits: outer 400 deg/s, 500 deg/s^2; middle 300, 300; inner 500, 1000.
  static std::array<AxisLimits, 3> reference_limits();

  explicit TurntableModel(std::array<AxisLimits, 3> limits = reference_limits(),
                          double table_zero_azimuth_deg = 0.0);

  // Position move to target_deg (any finite value, taken modulo 360) the shortest way round
  // (ties at 180 deg go positive), trapezoidal at accel_dps2 up to max_rate_dps; a moving axis
  // first decelerates to rest at accel_dps2. Throws hilt::InputError (naming the axis) for a bad
  // axis, a non-finite target, or a rate or acceleration that is not positive or beyond the limits.
  void move_to(int axis, double target_deg, double max_rate_dps, double accel_dps2, double t_s);
  // Rate mode: ramps from the present rate to rate_dps at accel_dps2 and holds it.
  void set_rate(int axis, double rate_dps, double accel_dps2, double t_s);
  // Every axis decelerates to rest at its last commanded acceleration (the axis limit if none)
  // and holds there in position mode with the rest angle as target.
  void stop_all(double t_s);

  // Exact at any t at or after the last command (and for a while before it: history is kept).
  AxisState axis(int axis, double t_s) const;
  ProfileSample sample(int axis, double t_s) const;  // unwrapped angle, rate, acceleration
  bool any_moving(double t_s) const;
  bool all_in_position(double t_s) const;
  // True when no axis moves over all of [t0_s, t1_s].
  bool at_rest_during(double t0_s, double t1_s) const noexcept;
  double next_breakpoint_after(double t_s) const noexcept;

  Eigen::Matrix3d C_b_n(double t_s) const;   // body (mounting plate) to ENU
  Eigen::Vector3d w_nb_b(double t_s) const;  // rate of the body relative to ENU, body axes, rad/s

  const AxisProfile& profile(int axis) const noexcept { return profiles_[axis]; }  // 0..2
  const std::array<AxisLimits, 3>& limits() const noexcept { return limits_; }
  double table_zero_azimuth_deg() const noexcept { return zero_azimuth_deg_; }
  // Bounded memory in long runs: history older than t_s is dropped.
  void forget_before(double t_s);
  // Moves as `table` does from now on and has moved so far (its profiles, modes and targets), its
  // own table zero kept: a copy of the one table under another unit of a batch (SharedWorld).
  void follow(const TurntableModel& table) {
    profiles_ = table.profiles_;
    modes_ = table.modes_;
    targets_deg_ = table.targets_deg_;
    last_accel_dps2_ = table.last_accel_dps2_;
  }

 private:
  void check_axis(int axis, const char* what) const;
  void check_motion(int axis, double rate_dps, double accel_dps2, const char* what) const;

  std::array<AxisLimits, 3> limits_;
  double zero_azimuth_deg_;
  std::array<AxisProfile, 3> profiles_{AxisProfile(0.0), AxisProfile(0.0), AxisProfile(0.0)};
  std::array<AxisMode, 3> modes_{AxisMode::kPosition, AxisMode::kPosition, AxisMode::kPosition};
  std::array<double, 3> targets_deg_{};
  std::array<double, 3> last_accel_dps2_{};
};

}  // namespace hilt::sim
