#include "turntable/attitude.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "core/angles.hpp"

namespace hilt::turntable {
namespace {
// cos(pitch) below this: body y (nearly) vertical, heading and roll are one rotation.
constexpr double kGimbalLockCos = 1e-9;

Eigen::Matrix3d rot(const Eigen::Vector3d& axis, double angle_deg) {
  return Eigen::AngleAxisd(angle_deg * kDegToRad, axis).toRotationMatrix();
}

// The Euler sequence shared by the ICD's attitude and the table's gimbals.
Eigen::Matrix3d zxy(double z_cw_deg, double x_deg, double y_deg) {
  return rot(Eigen::Vector3d::UnitZ(), -z_cw_deg) * rot(Eigen::Vector3d::UnitX(), x_deg) *
         rot(Eigen::Vector3d::UnitY(), y_deg);
}

// Inverse of zxy: z_cw, x in [-90, 90], y.
std::array<double, 3> zxy_angles(const Eigen::Matrix3d& C) {
  // Body y in n: (sin z cos x, cos z cos x, sin x); z row of C: (-cos x sin y, sin x, cos x cos y).
  const double sx = std::clamp(C(2, 1), -1.0, 1.0);
  const double x = std::asin(sx);
  const double cx = std::cos(x);
  double z = 0;
  double y = 0;
  if (cx > kGimbalLockCos) {
    z = std::atan2(C(0, 1), C(1, 1));
    y = std::atan2(-C(2, 0), C(2, 2));
  } else {
    // y = 0: C = Rz(-z) Rx(+-90); its x column is (cos z, -sin z, 0).
    z = std::atan2(-C(1, 0), C(0, 0));
  }
  return {z / kDegToRad, x / kDegToRad, y / kDegToRad};
}
}  // namespace

Eigen::Matrix3d C_b_n_from_attitude(const Attitude& a) {
  return zxy(a.heading_deg, a.pitch_deg, a.roll_deg);
}

Attitude attitude_from_C_b_n(const Eigen::Matrix3d& C_b_n) {
  const auto [z, x, y] = zxy_angles(C_b_n);
  return {wrap_360(z), x, wrap_180(y)};
}

Eigen::Matrix3d C_b_n_from_axes(const AxisAngles& axes, double table_zero_azimuth_deg) {
  return zxy(table_zero_azimuth_deg + axes[0], axes[1], axes[2]);
}

AxisAngles axes_for_attitude(const Attitude& attitude, double table_zero_azimuth_deg) {
  const auto [z, x, y] = zxy_angles(C_b_n_from_attitude(attitude));
  return {wrap_360(z - table_zero_azimuth_deg), wrap_360(x), wrap_360(y)};
}

Attitude attitude_for_axes(const AxisAngles& axes, double table_zero_azimuth_deg) {
  return attitude_from_C_b_n(C_b_n_from_axes(axes, table_zero_azimuth_deg));
}

AxisAngles set_attitude(Turntable& table, const Attitude& attitude, double table_zero_azimuth_deg,
                        const MoveProfile& profile) {
  const AxisAngles target = axes_for_attitude(attitude, table_zero_azimuth_deg);
  table.move_axes(target, profile.max_rate_dps, profile.accel_dps2);
  return target;
}

AxisAngles set_enu(Turntable& table, double table_zero_azimuth_deg, const MoveProfile& profile) {
  return set_attitude(table, Attitude{}, table_zero_azimuth_deg, profile);
}

}  // namespace hilt::turntable
