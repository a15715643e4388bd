// Expected scheme durations against the ICD's figure (972 s plus the accelerations).
#include "procedures/scheme_timing.hpp"

#include <gtest/gtest.h>

namespace hilt::procedures {
namespace {

constexpr double kTolS = 1e-9;

TEST(SchemeTiming, DefaultSchemeIsTheIcdFigurePlusRamps) {
  // 16 inner moves of 360 deg at 6 deg/s (960 s) + 2 flips of 180 deg at 30 deg/s (12 s) = 972 s,
  // plus one ramp time per move: 16 * 6/50 + 2 * 30/100.
  EXPECT_NEAR(scheme_duration_s(6, 4, 30, 180), 972.0 + 16 * 0.12 + 2 * 0.3, kTolS);
}

TEST(SchemeTiming, ShortMoveIsATriangle) {
  // 1 deg at 60 deg/s with 100 deg/s^2 never reaches the rate: 2*sqrt(1/100).
  EXPECT_NEAR(scheme_duration_s(6, 1, 60, 1) - 4 * (60 + 0.12), 2 * 0.2, kTolS);
}

TEST(SchemeTiming, StepSumsRatesAndRests) {
  SchemeParams s;
  s.inner_rates_dps = {1, 6, 12};
  s.rest_s = 10;
  const double expected = 30 + scheme_duration_s(1, 4, 30, 180) + scheme_duration_s(6, 4, 30, 180) +
                          scheme_duration_s(12, 4, 30, 180);
  EXPECT_NEAR(scheme_step_duration_s(s), expected, kTolS);
  // The acceptance scheme is about 2 h of rig time.
  EXPECT_NEAR(expected / 3600.0, 2.0, 0.05);
}

}  // namespace
}  // namespace hilt::procedures
