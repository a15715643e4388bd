#include "sim/nav_computer.hpp"

#include <gtest/gtest.h>

#include "sim/rotations.hpp"
#include "sim/site.hpp"

namespace hilt::sim {
namespace {

TEST(NavComputer, RotationVectorToQuaternionIsExactAndSmoothNearZero) {
  for (double a : {1e-9, 1e-6, 1e-3, 0.5, 3.0}) {
    const Eigen::Vector3d axis = Eigen::Vector3d(1, -2, 0.5).normalized();
    const Eigen::Quaterniond q = rotation_vector_to_quaternion(a * axis);
    const Eigen::Quaterniond ref(Eigen::AngleAxisd(a, axis));
    EXPECT_LT((q.coeffs() - ref.coeffs()).norm(), 1e-15) << a;
  }
}

TEST(NavComputer, StaysAtRestWithExactIncrements) {
  const double lat = 40.0 * kDegToRad, T = 0.005;
  const Eigen::Matrix3d C_u_n = active_z(0.4) * active_x(0.1);
  NavComputer nav;
  nav.reset(C_u_n, lat, 1.0, 50.0);
  const Eigen::Vector3d dtheta = C_u_n.transpose() * w_ie_n(lat) * T;
  const Eigen::Vector3d dv =
      C_u_n.transpose() * Eigen::Vector3d(0, 0, normal_gravity_mps2(lat, 50.0)) * T;
  for (int k = 0; k < 120000; ++k) nav.update(dtheta, dv, T);  // 10 min
  EXPECT_LT(nav.v_n().norm(), 1e-9);
  EXPECT_LT((nav.C_u_n() - C_u_n).norm(), 1e-11);
  EXPECT_NEAR(nav.lat_rad(), lat, 1e-14);
}

TEST(NavComputer, AccelerometerBiasIntegratesIntoVelocityBeforeSchuler) {
  const double lat = 40.0 * kDegToRad, T = 0.005, bias = 1e-4;  // ~10 ug east
  NavComputer nav;
  nav.reset(Eigen::Matrix3d::Identity(), lat, 0.0, 0.0);
  const Eigen::Vector3d dtheta = w_ie_n(lat) * T;
  const Eigen::Vector3d dv(bias * T, 0, normal_gravity_mps2(lat, 0.0) * T);
  for (int k = 0; k < 12000; ++k) nav.update(dtheta, dv, T);  // 60 s << Schuler period
  EXPECT_NEAR(nav.v_n().x(), bias * 60.0, 0.01 * bias * 60.0);
  EXPECT_EQ(nav.v_n().z(), 0.0);  // vertical channel held
  EXPECT_EQ(nav.height_m(), 0.0);
}

}  // namespace
}  // namespace hilt::sim
