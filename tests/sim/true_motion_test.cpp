#include "sim/true_motion.hpp"

#include <gtest/gtest.h>

#include "sim/rotations.hpp"

namespace hilt::sim {
namespace {

constexpr double kDirTol = 1e-12;
constexpr double kRateTolRps = 1e-8;
constexpr double kIncrementTolRad = 1e-13;

TEST(TrueMotion, CbuIsTheIcdProductAndPositiveAnglesTurnTheImuRightHanded) {
  const double a = 0.3, b = -1.1;
  EXPECT_TRUE(C_b_u(a, b).isApprox(icd_R_z(a) * icd_R_y(b), 1e-15));
  // Inner +90: the IMU's x axis points along body y (right-handed about z).
  const Eigen::Matrix3d C_u_b_in = C_b_u(kPi / 2, 0).transpose();
  EXPECT_TRUE((C_u_b_in * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), kDirTol));
  // Outer +90: the IMU's z axis points along body x (right-handed about y).
  const Eigen::Matrix3d C_u_b_out = C_b_u(0, kPi / 2).transpose();
  EXPECT_TRUE((C_u_b_out * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitX(), kDirTol));
}

struct Rig {
  TurntableModel table{TurntableModel::reference_limits(), 20.0};
  GimbalModel gimbals;
  Site site;
  TrueMotion motion{table, gimbals, site};
};

TEST(TrueMotion, RateIsTheDerivativeOfTheAttitudePlusEarthRate) {
  Rig rig;
  rig.table.set_rate(TurntableModel::kOuter, 10.0, 100.0, 0.0);
  rig.table.set_rate(TurntableModel::kMiddle, 5.0, 100.0, 0.0);
  rig.gimbals.start_scheme(SchemeParams{12.0, 1, 30.0, 180.0}, 0.0);
  for (double t : {0.03, 5.0, 61.0, 63.0}) {  // ramps, inner pass, outer flip, outer flip
    const double h = 1e-5;
    const Eigen::Matrix3d dC = (rig.motion.C_u_n(t + h) - rig.motion.C_u_n(t - h)) / (2 * h);
    const Eigen::Matrix3d W = rig.motion.C_u_n(t).transpose() * dC;  // [w_nu_u x]
    const Eigen::Vector3d w_nu_u(W(2, 1), W(0, 2), W(1, 0));
    const Eigen::Vector3d expected = w_nu_u + rig.motion.C_u_n(t).transpose() * rig.motion.w_ie_n();
    EXPECT_LT((rig.motion.w_iu_u(t) - expected).norm(), kRateTolRps) << "t = " << t;
  }
}

TEST(TrueMotion, IncrementsAgreeWithFineIntegrationAcrossBreakpoints) {
  Rig rig;
  rig.gimbals.start_scheme(SchemeParams{12.0, 1, 30.0, 180.0}, 0.0);
  rig.table.move_to(TurntableModel::kOuter, 30.0, 20.0, 400.0, 0.0);
  // Intervals around the first ramp end (0.24 s), the turn-round (30.24 s) and a flip start.
  for (double t0 : {0.2375, 30.2375, 60.4775, 60.48}) {
    const double t1 = t0 + 0.005;
    const int n = 20000;
    Eigen::Vector3d gyro = Eigen::Vector3d::Zero(), accel = Eigen::Vector3d::Zero();
    for (int i = 0; i < n; ++i) {  // midpoint rule, error ~ (T/n)^2
      const double t = t0 + (i + 0.5) * (t1 - t0) / n;
      gyro += rig.motion.w_iu_u(t) * (t1 - t0) / n;
      accel += rig.motion.f_u(t) * (t1 - t0) / n;
    }
    EXPECT_LT((rig.motion.gyro_increment(t0, t1) - gyro).norm(), kIncrementTolRad) << t0;
    EXPECT_LT((rig.motion.accel_increment(t0, t1) - accel).norm(), 1e-10) << t0;
  }
}

TEST(TrueMotion, AtRestTheIncrementsAreEarthRateAndGravity) {
  Rig rig;
  const double T = 0.005;
  const Eigen::Matrix3d C_n_u = rig.motion.C_u_n(0.0).transpose();
  EXPECT_LT((rig.motion.gyro_increment(1.0, 1.0 + T) - C_n_u * rig.motion.w_ie_n() * T).norm(),
            1e-20);
  EXPECT_LT((rig.motion.accel_increment(1.0, 1.0 + T) -
             C_n_u * Eigen::Vector3d(0, 0, rig.motion.gravity_mps2()) * T)
                .norm(),
            1e-14);  // rounding of g T
}

}  // namespace
}  // namespace hilt::sim
