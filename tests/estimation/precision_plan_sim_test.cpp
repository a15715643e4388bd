// Exploration: predicted vs achieved.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "estimation/precision_plan.hpp"
#include "sim_series.hpp"

namespace hilt::estimation {
namespace {

int seeds() {
  const char* env = std::getenv("HILT_ACCURACY_SEEDS");
  const int n = env ? std::atoi(env) : 1;
  return n > 0 ? n : 1;
}

TEST(PlanExplore, PredictedVsAchieved) {
  const std::vector<double> rates{1, 6, 12};
  for (double grade : {1.0, 3.0, 10.0}) {
    UnitNoise noise;
    noise.gyro_arw_dpsh *= grade;
    noise.accel_vrw_ug_rhz *= grade;
    SchemeGeometry g;
    g.inner_rates_dps = rates;
    g.cycles = 1;
    g.rest_s = 10;
    g.tail_s = 10;
    const auto pred = predict_blocks(g, 4, noise);
    for (const auto& p : pred)
      std::printf(
          "grade %g blocks %d: pred ge %.3g h %.3g ga %.3g nonlin %.3g ev %d fl %d t %.0f\n", grade,
          p.blocks, p.dt_ge_stderr_s.value_or(-1), p.hysteresis_stderr_deg.value_or(-1),
          p.dt_ga_stderr_s.value_or(-1), p.min_nonlinearity_s.value_or(-1), p.inner_events, p.flips,
          p.rig_time_s);
    for (int k : {1, 4}) {
      for (int s = 1; s <= seeds(); ++s) {
        sim::WorldConfig c;
        c.seed = 1000 + s;
        c.encoder_delay_s = 3.5e-4;
        c.accel_delay_s = 5.2e-4;
        c.imu.gyro_arw_dpsh *= grade;
        c.imu.accel_vrw_ug_rhz *= grade;
        sim::CaptureProgram prog;
        prog.inner_rates_dps.clear();
        for (int b = 0; b < k; ++b)
          prog.inner_rates_dps.insert(prog.inner_rates_dps.end(), rates.begin(), rates.end());
        prog.cycles = 1;
        prog.rest_before_s = 10;
        prog.gap_s = 10;
        prog.rest_after_s = 10;
        const AnalysisResult r = analyze_series(simulate(c, prog));
        ASSERT_TRUE(r.gyro_encoder && r.gyro_accel);
        double arw = 0, vrw = 0;
        for (auto& run : r.gyro_encoder->runs) arw += run.arw_dpsh / r.gyro_encoder->runs.size();
        for (auto& f : r.gyro_accel->flips)
          vrw += f.vrw_mps_per_rts / 9.80665e-6 / r.gyro_accel->flips.size();
        double lvl = 0, chi = 0;
        for (auto& run : r.gyro_encoder->runs) {
          lvl += run.level_noise_deg / r.gyro_encoder->runs.size();
          chi += run.chi2_per_dof / r.gyro_encoder->runs.size();
        }
        const auto& p = pred[k - 1];
        std::printf(
            "  grade %g k %d seed %d: ge %.3g (%.2f) h %.3g (%.2f) ga %.3g (%.2f)  arw %.3g vrw "
            "%.3g lvl %.3g chi %.2f flips %zu ev %zu\n",
            grade, k, s, r.gyro_encoder->stderr_s, r.gyro_encoder->stderr_s / *p.dt_ge_stderr_s,
            r.gyro_encoder->hysteresis_stderr_deg,
            r.gyro_encoder->hysteresis_stderr_deg / p.hysteresis_stderr_deg.value_or(1),
            r.gyro_accel->stderr_s, r.gyro_accel->stderr_s / *p.dt_ga_stderr_s, arw, vrw, lvl, chi,
            r.gyro_accel->flips.size(), r.gyro_encoder->events.size());
      }
    }
  }
}

}  // namespace
}  // namespace hilt::estimation
