#include "sim/nav_computer.hpp"

#include <cmath>

#include "sim/site.hpp"

namespace hilt::sim {

Eigen::Quaterniond rotation_vector_to_quaternion(const Eigen::Vector3d& v) noexcept {
  const double a2 = v.squaredNorm();
  double c, s_over_a;  // cos(a/2), sin(a/2)/a
  if (a2 < 1e-12) {
    c = 1.0 - a2 / 8.0 + a2 * a2 / 384.0;
    s_over_a = 0.5 - a2 / 48.0 + a2 * a2 / 3840.0;
  } else {
    const double a = std::sqrt(a2);
    c = std::cos(0.5 * a);
    s_over_a = std::sin(0.5 * a) / a;
  }
  return {c, s_over_a * v.x(), s_over_a * v.y(), s_over_a * v.z()};
}

void NavComputer::reset(const Eigen::Matrix3d& C_u_n, double lat_rad, double lon_rad,
                        double height_m) {
  q_u_n_ = Eigen::Quaterniond(C_u_n).normalized();
  v_n_.setZero();
  lat_rad_ = lat_rad;
  lon_rad_ = lon_rad;
  height_m_ = height_m;
  have_prev_ = false;
  prev_dtheta_.setZero();
  prev_dv_.setZero();
}

void NavComputer::update(const Eigen::Vector3d& dtheta, const Eigen::Vector3d& dv, double dt_s) {
  const double sin_lat = std::sin(lat_rad_), cos_lat = std::cos(lat_rad_);
  const double sin2 = sin_lat * sin_lat;
  const EarthRadii radii = earth_radii_from_sin2(sin2);
  const double r_north = radii.meridian_m + height_m_;
  const double r_east = radii.normal_m + height_m_;
  const Eigen::Vector3d w_ie(0.0, kEarthRateRps * cos_lat, kEarthRateRps * sin_lat);
  const Eigen::Vector3d w_en(-v_n_.y() / r_north, v_n_.x() / r_east,
                             v_n_.x() * (sin_lat / cos_lat) / r_east);
  const Eigen::Vector3d zeta = (w_ie + w_en) * dt_s;

  // Velocity (before the attitude moves on: it uses C_u^n(k-1)).
  Eigen::Vector3d dv_u = dv + 0.5 * dtheta.cross(dv);
  Eigen::Vector3d phi = dtheta;
  if (have_prev_) {
    dv_u += (prev_dtheta_.cross(dv) + prev_dv_.cross(dtheta)) / 12.0;
    phi += prev_dtheta_.cross(dtheta) / 12.0;
  }
  const Eigen::Vector3d dv_n0 = q_u_n_ * dv_u;
  const Eigen::Vector3d dv_sf = dv_n0 - 0.5 * zeta.cross(dv_n0);
  const Eigen::Vector3d g_n(0.0, 0.0, -normal_gravity_from_sin2_mps2(sin2, height_m_));
  const Eigen::Vector3d v_old = v_n_;
  v_n_ += dv_sf + (g_n - (2.0 * w_ie + w_en).cross(v_old)) * dt_s;
  v_n_.z() = 0.0;  // vertical channel held

  // Attitude.
  q_u_n_ = rotation_vector_to_quaternion(-zeta) * q_u_n_ * rotation_vector_to_quaternion(phi);
  q_u_n_.normalize();

  // Position from the mean velocity; height held.
  const Eigen::Vector3d v_mean = 0.5 * (v_old + v_n_);
  lat_rad_ += v_mean.y() / r_north * dt_s;
  lon_rad_ += v_mean.x() / (r_east * cos_lat) * dt_s;

  prev_dtheta_ = dtheta;
  prev_dv_ = dv;
  have_prev_ = true;
}

}  // namespace hilt::sim
