#include "sim/encoder_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hilt::sim {
namespace {

constexpr double kCountDeg = 360.0 / (1u << 26);  // 5.36e-6 deg

TEST(EncoderModel, QuantisesToTheNearestCountAndWraps) {
  EncoderModel e;
  EXPECT_EQ(e.read(0.0, 0.0), 0u);
  EXPECT_EQ(e.read(kCountDeg * 0.49, 0.0), 0u);
  EXPECT_EQ(e.read(kCountDeg * 0.51, 0.0), 1u);
  EXPECT_EQ(e.read(180.0, 0.0), 1u << 25);
  EXPECT_EQ(e.read(360.0, 0.0), 0u);
  EXPECT_EQ(e.read(-kCountDeg, 0.0), (1u << 26) - 1);
  EXPECT_EQ(e.read(360.0 - kCountDeg * 0.4, 0.0), 0u);  // rounds up to 2^26 = 0
  EXPECT_EQ(e.read(720.0 + 90.0, 0.0), 1u << 24);
  EXPECT_DOUBLE_EQ(EncoderModel::counts_to_deg(1u << 24), 90.0);
}

TEST(EncoderModel, HysteresisFollowsTheLastDirection) {
  constexpr double kH = 2e-4;
  EncoderModel e(EncoderErrors{kH, 0.0, 0.0});
  const double at = 10.0;
  auto deg = [](std::uint32_t c) { return EncoderModel::counts_to_deg(c); };
  EXPECT_NEAR(deg(e.read(at, 0.0)), at + kH / 2, kCountDeg);  // before any motion: as forward
  EXPECT_NEAR(deg(e.read(at, -1.0)), at - kH / 2, kCountDeg);
  EXPECT_NEAR(deg(e.read(at, 0.0)), at - kH / 2, kCountDeg);  // at rest: keeps the last
  EXPECT_NEAR(deg(e.read(at, 1.0)), at + kH / 2, kCountDeg);
}

TEST(EncoderModel, FirstHarmonicError) {
  constexpr double kAmp = 0.005, kPhase = 30.0;
  EncoderModel e(EncoderErrors{0.0, kAmp, kPhase});
  for (double a : {0.0, 60.0, 200.0, 330.0}) {
    const double expected = a + kAmp * std::sin((a + kPhase) * 3.14159265358979323846 / 180.0);
    EXPECT_NEAR(EncoderModel::counts_to_deg(e.read(a, 1.0)), expected, kCountDeg) << a;
  }
}

}  // namespace
}  // namespace hilt::sim
