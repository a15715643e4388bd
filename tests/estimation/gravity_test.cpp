#include "estimation/gravity.hpp"

#include <gtest/gtest.h>

namespace hilt::estimation {
namespace {

constexpr double kGravityTolMps2 = 1e-8;

TEST(Wgs84Gravity, EquatorAndPoleAtTheEllipsoid) {
  EXPECT_NEAR(wgs84_gravity_mps2(0, 0), 9.7803253359, kGravityTolMps2);
  EXPECT_NEAR(wgs84_gravity_mps2(90, 0), 9.8321849378, kGravityTolMps2);
  EXPECT_NEAR(wgs84_gravity_mps2(-90, 0), 9.8321849378, kGravityTolMps2);
}

TEST(Wgs84Gravity, AgreesWithTheSharedSamplesSite) {
  // The reference samples' truth (tests/data), "site": 40 deg N, 50 m.
  EXPECT_NEAR(wgs84_gravity_mps2(40, 50), 9.801542568502226, 1e-8);
}

TEST(Wgs84Gravity, DecreasesWithHeight) {
  EXPECT_NEAR(wgs84_gravity_mps2(30, 0) - wgs84_gravity_mps2(30, 1000), 3.08e-3, 2e-5);
}

}  // namespace
}  // namespace hilt::estimation
