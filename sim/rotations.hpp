#pragma once
// Elementary rotation matrices, with the two conventions the ICDs use spelled out.
// Active: R * v rotates the vector v right-handedly by a about the axis (same frame).
// Passive (ICD RINS-SER-1): the transpose of the active one; it maps coordinates in a frame into
// a frame that is turned right-handedly by a about the axis.
#include <Eigen/Core>
#include <cmath>
#include <numbers>

#include "core/angles.hpp"

namespace hilt::sim {

inline constexpr double kPi = std::numbers::pi;
using hilt::kDegToRad;
using hilt::kRadToDeg;

// From the angle's cosine and sine, for callers that keep them (CachedSinCos).
inline Eigen::Matrix3d active_x(double c, double s) {
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, c, -s, 0, s, c;
  return r;
}
inline Eigen::Matrix3d active_y(double c, double s) {
  Eigen::Matrix3d r;
  r << c, 0, s, 0, 1, 0, -s, 0, c;
  return r;
}
inline Eigen::Matrix3d active_z(double c, double s) {
  Eigen::Matrix3d r;
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}
inline Eigen::Matrix3d active_x(double a_rad) { return active_x(std::cos(a_rad), std::sin(a_rad)); }
inline Eigen::Matrix3d active_y(double a_rad) { return active_y(std::cos(a_rad), std::sin(a_rad)); }
inline Eigen::Matrix3d active_z(double a_rad) { return active_z(std::cos(a_rad), std::sin(a_rad)); }

// ICD RINS-SER-1: R_z(a) = [[cos a, sin a, 0], [-sin a, cos a, 0], [0, 0, 1]].
inline Eigen::Matrix3d icd_R_z(double a_rad) { return active_z(a_rad).transpose(); }
// ICD RINS-SER-1: R_y(a) = [[cos a, 0, -sin a], [0, 1, 0], [sin a, 0, cos a]].
inline Eigen::Matrix3d icd_R_y(double a_rad) { return active_y(a_rad).transpose(); }

// The sine and cosine of the last angle set, computed again only when the angle changes: a gimbal
// at rest (the outer one through every inner pass) keeps its angle, and sincos is the largest
// single cost of the simulator.
struct CachedSinCos {
  double angle_rad = NAN, sin = 0.0, cos = 1.0;
  void set(double a_rad) noexcept {
    if (a_rad == angle_rad) return;
    angle_rad = a_rad;
    sin = std::sin(a_rad);
    cos = std::cos(a_rad);
  }
};

// C_b^u of the ICD: maps body coordinates into IMU coordinates for the two encoder angles.
inline Eigen::Matrix3d C_b_u(double inner_rad, double outer_rad) {
  return icd_R_z(inner_rad) * icd_R_y(outer_rad);
}
inline Eigen::Matrix3d C_b_u(const CachedSinCos& inner, const CachedSinCos& outer) {
  return active_z(inner.cos, inner.sin).transpose() * active_y(outer.cos, outer.sin).transpose();
}

inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

}  // namespace hilt::sim
