// The one angle wrap: half-open ranges, so every angle has exactly one representative.
#include "core/angles.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hilt {
namespace {

TEST(Angles, Wrap360IsHalfOpenAtZero) {
  EXPECT_EQ(wrap_360(0.0), 0.0);
  EXPECT_EQ(wrap_360(360.0), 0.0);
  EXPECT_EQ(wrap_360(720.0), 0.0);
  EXPECT_EQ(wrap_360(-90.0), 270.0);
  EXPECT_EQ(wrap_360(-360.0), 0.0);
  EXPECT_EQ(wrap_360(359.5), 359.5);
  EXPECT_EQ(wrap_360(1000.25), 280.25);
  // fmod of a tiny negative is tiny, +360 rounds to 360: must come back as 0, not 360.
  EXPECT_EQ(wrap_360(-1e-17), 0.0);
  EXPECT_LT(wrap_360(-1e-13), 360.0);
}

TEST(Angles, Wrap180IsHalfOpenAtPlus180) {
  EXPECT_EQ(wrap_180(180.0), -180.0);
  EXPECT_EQ(wrap_180(-180.0), -180.0);
  EXPECT_EQ(wrap_180(179.5), 179.5);
  EXPECT_EQ(wrap_180(190.0), -170.0);
  EXPECT_EQ(wrap_180(-190.0), 170.0);
  EXPECT_EQ(wrap_180(540.0), -180.0);
  EXPECT_EQ(wrap_180(0.0), 0.0);
  EXPECT_EQ(wrap_180(-1e-17), 0.0);
}

TEST(Angles, EveryWrappedAngleIsInRangeAndCongruent) {
  for (double a = -1000.0; a <= 1000.0; a += 0.37) {
    const double w360 = wrap_360(a);
    const double w180 = wrap_180(a);
    EXPECT_GE(w360, 0.0) << a;
    EXPECT_LT(w360, 360.0) << a;
    EXPECT_GE(w180, -180.0) << a;
    EXPECT_LT(w180, 180.0) << a;
    EXPECT_NEAR(std::remainder(w360 - a, 360.0), 0.0, 1e-9) << a;
    EXPECT_NEAR(std::remainder(w180 - a, 360.0), 0.0, 1e-9) << a;
    EXPECT_EQ(wrap_360(w360), w360) << a;  // stable
  }
}

}  // namespace
}  // namespace hilt
