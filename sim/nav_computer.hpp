#pragma once
// The unit's strapdown navigation computer in East-North-Up, one update per navigation cycle from
// the cycle's gyro and accelerometer increments (IMU frame u):
//   attitude: C_u^n(k) = exp(-[zeta x]) C_u^n(k-1) exp([phi x]),
//             phi = dtheta_k + dtheta_{k-1} x dtheta_k / 12 (coning),  zeta = w_in^n T
//   velocity: dv_u = dv_k + dtheta_k x dv_k / 2 (rotation)
//                    + (dtheta_{k-1} x dv_k + dv_{k-1} x dtheta_k) / 12 (sculling)
//             v(k) = v(k-1) + (I - [zeta x]/2) C_u^n(k-1) dv_u
//                    + (g^n - (2 w_ie^n + w_en^n) x v(k-1)) T
//   position: latitude, longitude from the mean velocity over the cycle; the vertical channel is
//             held (v_up = 0, height fixed), as in the reference unit.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace hilt::sim {

class NavComputer {
 public:
  // Restarts at rest from an attitude and position.
  void reset(const Eigen::Matrix3d& C_u_n, double lat_rad, double lon_rad, double height_m);
  void update(const Eigen::Vector3d& dtheta_rad, const Eigen::Vector3d& dv_mps, double dt_s);

  Eigen::Matrix3d C_u_n() const { return q_u_n_.toRotationMatrix(); }
  const Eigen::Vector3d& v_n() const noexcept { return v_n_; }
  double lat_rad() const noexcept { return lat_rad_; }
  double lon_rad() const noexcept { return lon_rad_; }
  double height_m() const noexcept { return height_m_; }

 private:
  Eigen::Quaterniond q_u_n_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_n_ = Eigen::Vector3d::Zero();
  double lat_rad_ = 0.0, lon_rad_ = 0.0, height_m_ = 0.0;
  Eigen::Vector3d prev_dtheta_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d prev_dv_ = Eigen::Vector3d::Zero();
  bool have_prev_ = false;
};

// Quaternion of a rotation vector (exact, with a series near zero).
Eigen::Quaterniond rotation_vector_to_quaternion(const Eigen::Vector3d& v) noexcept;

}  // namespace hilt::sim
