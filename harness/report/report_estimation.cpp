#include "harness/report/report_estimation.hpp"

namespace hilt::harness {
namespace {

LineFit to_line(const estimation::FitLine& line, double t_ref) {
  LineFit fit;
  fit.t_ref = t_ref;
  fit.t0 = line.from_s;
  fit.t1 = line.to_s;
  fit.level = line.level;
  fit.slope = line.slope;
  return fit;
}

}  // namespace

CaptureEvents events_from_analysis(const estimation::AnalysisResult& result) {
  CaptureEvents events;
  if (result.gyro_encoder) {
    for (const estimation::InnerEvent& e : result.gyro_encoder->events) {
      if (e.kind != "turn_round" || e.dir_after == e.dir_before || e.cos_outer == 0) continue;
      TurnRoundEvent t;
      t.t_s = e.time_s;
      t.rate_dps = e.rate_dps;
      t.dir_before = e.dir_before;
      t.dir_after = e.dir_after;
      t.outer_deg = e.outer_deg;
      t.ramp_t0 = e.ramp_start_s;
      t.ramp_t1 = e.ramp_end_s;
      t.before = to_line(e.before, e.time_s);
      t.after = to_line(e.after, e.time_s);
      t.step_deg = e.step_deg;
      t.normaliser = 2.0 / (e.cos_outer * (e.dir_after - e.dir_before));
      t.stair_deg = e.stair_deg;
      t.stair_stderr_deg = e.stair_stderr_deg;
      events.turn_rounds.push_back(t);
    }
  }
  if (result.gyro_accel) {
    events.gravity_mps2 = result.gyro_accel->gravity_mps2;
    for (const estimation::FlipEvent& f : result.gyro_accel->flips) {
      FlipEvent e;
      e.t_start = f.start_s;
      e.t_end = f.end_s;
      e.t_mid = f.mid_s;
      e.angle_deg = f.angle_deg;
      e.rate_dps = f.rate_dps;
      e.before = to_line(f.before, f.mid_s);
      e.after = to_line(f.after, f.mid_s);
      e.step_mps = f.stair_mps;
      e.step_stderr_mps = f.stderr_mps;
      e.dt_ga_s = f.gain_mps_per_s != 0 ? f.stair_mps / f.gain_mps_per_s : 0;
      events.flips.push_back(e);
    }
  }
  return events;
}

std::optional<StairLine> stair_line_from_analysis(const estimation::AnalysisResult& result) {
  if (!result.gyro_encoder) return std::nullopt;
  const estimation::GyroEncoderResult& g = *result.gyro_encoder;
  return StairLine{g.delay_s, g.stderr_s, g.hysteresis_deg, g.hysteresis_stderr_deg,
                   "estimation library"};
}

std::vector<RateStair> rate_stairs_from_analysis(const estimation::AnalysisResult& result) {
  std::vector<RateStair> out;
  if (!result.gyro_encoder) return out;
  for (const estimation::RateStair& r : result.gyro_encoder->rates) {
    if (r.turnrounds == 0) continue;  // a rate seen only in starts and stops has no full stair
    out.push_back({r.rate_dps, r.stair_deg, r.stderr_deg, r.turnrounds});
  }
  return out;
}

}  // namespace hilt::harness
