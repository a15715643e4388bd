#include "sim/site.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "sim/rotations.hpp"

namespace hilt::sim {
namespace {

constexpr double kGravityTol = 1e-12;  // m/s^2
constexpr double kRadiusTol = 1e-6;    // m

TEST(Site, NormalGravityMatchesWgs84AndTheIndependentGenerator) {
  EXPECT_NEAR(normal_gravity_mps2(0.0, 0.0), 9.7803253359, kGravityTol);
  EXPECT_NEAR(normal_gravity_mps2(90.0 * kDegToRad, 0.0), 9.8321849378, 1e-9);
  // The shared samples' truth: 40 deg N, 50 m.
  EXPECT_NEAR(normal_gravity_mps2(40.0 * kDegToRad, 50.0), 9.801542568502226, 1e-12);
  // Free-air gradient about -3.086e-6 s^-2.
  const double gradient =
      (normal_gravity_mps2(0.7, 1000.0) - normal_gravity_mps2(0.7, 0.0)) / 1000.0;
  EXPECT_NEAR(gradient, -3.086e-6, 0.01e-6);
}

TEST(Site, RadiiOfCurvature) {
  const EarthRadii equator = earth_radii(0.0);
  EXPECT_NEAR(equator.normal_m, kWgs84A, kRadiusTol);
  EXPECT_NEAR(equator.meridian_m, kWgs84A * (1.0 - kWgs84E2), kRadiusTol);
  const EarthRadii pole = earth_radii(kPi / 2);
  EXPECT_NEAR(pole.normal_m, pole.meridian_m, kRadiusTol);  // both a / sqrt(1 - e2)
}

TEST(Site, EarthRateInEnu) {
  const Eigen::Vector3d w = w_ie_n(40.0 * kDegToRad);
  EXPECT_EQ(w.x(), 0.0);
  EXPECT_NEAR(w.norm(), 7.292115e-5, 1e-18);
  EXPECT_NEAR(std::atan2(w.z(), w.y()), 40.0 * kDegToRad, 1e-15);
}

}  // namespace
}  // namespace hilt::sim
