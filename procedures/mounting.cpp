#include "procedures/mounting.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "core/angles.hpp"

namespace hilt::procedures {

namespace {

Eigen::Matrix3d body_to_nav(double heading_deg, double pitch_deg, double roll_deg) {
  const double h = -heading_deg * kDegToRad, p = pitch_deg * kDegToRad, r = roll_deg * kDegToRad;
  return (Eigen::AngleAxisd(h, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(p, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(r, Eigen::Vector3d::UnitY()))
      .toRotationMatrix();
}

}  // namespace

Attitude mounted_attitude(const Attitude& table, const Mounting& mounting) {
  if (mounting.is_zero()) return {wrap_360(table.heading_deg), table.pitch_deg, table.roll_deg};
  const Eigen::Matrix3d c = body_to_nav(table.heading_deg, table.pitch_deg, table.roll_deg) *
                            body_to_nav(mounting.yaw_deg, mounting.pitch_deg, mounting.roll_deg);
  // The NAV frame's extraction (as the unit reports them).
  Attitude a;
  a.heading_deg = wrap_360(std::atan2(c(0, 1), c(1, 1)) * kRadToDeg);
  a.pitch_deg = std::asin(std::clamp(c(2, 1), -1.0, 1.0)) * kRadToDeg;
  a.roll_deg = std::atan2(-c(2, 0), c(2, 2)) * kRadToDeg;
  return a;
}

}  // namespace hilt::procedures
