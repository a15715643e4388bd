#include "estimation/result_format.hpp"

#include <fmt/format.h>

namespace hilt::estimation {
namespace {

using nlohmann::json;

json line_json(const FitLine& l) {
  return {{"from_s", l.from_s}, {"to_s", l.to_s}, {"level", l.level}, {"slope", l.slope}};
}

json optional_number(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

json rate_json(const RateStair& r) {
  return {{"rate_dps", r.rate_dps},
          {"stair_deg", r.stair_deg},
          {"stderr_deg", r.stderr_deg},
          {"turnrounds", r.turnrounds},
          {"starts_stops", r.starts_stops},
          {"half_stair_deg", r.half_stair_deg},
          {"half_stair_stderr_deg", r.half_stair_stderr_deg},
          {"fitted_deg", r.fitted_deg},
          {"normalized_residual", r.normalized_residual}};
}

json event_json(const InnerEvent& e) {
  return {{"kind", e.kind},
          {"time_s", e.time_s},
          {"ramp_start_s", e.ramp_start_s},
          {"ramp_end_s", e.ramp_end_s},
          {"window_start_s", e.window_start_s},
          {"window_end_s", e.window_end_s},
          {"rate_dps", e.rate_dps},
          {"dir_before", e.dir_before},
          {"dir_after", e.dir_after},
          {"outer_deg", e.outer_deg},
          {"cos_outer", e.cos_outer},
          {"hysteresis_change", e.hysteresis_change},
          {"hysteresis_coeff", e.hysteresis_coeff},
          {"delay_s", e.delay_s},
          {"delay_stderr_s", e.delay_stderr_s},
          {"step_deg", e.step_deg},
          {"step_stderr_deg", e.step_stderr_deg},
          {"stair_deg", e.stair_deg},
          {"stair_stderr_deg", e.stair_stderr_deg},
          {"normalized_residual", e.normalized_residual},
          {"heading_before", line_json(e.before)},
          {"heading_after", line_json(e.after)}};
}

json heading_run_json(const HeadingRunFit& r) {
  return {{"start_s", r.start_s},
          {"end_s", r.end_s},
          {"outer_deg", r.outer_deg},
          {"drift_dps", r.drift_dps},
          {"drift_stderr_dps", r.drift_stderr_dps},
          {"curvature_deg", r.curvature_deg},
          {"scale_factor", r.scale_factor},
          {"harmonic1_deg", r.harmonic1_deg},
          {"harmonic1_phase_deg", r.harmonic1_phase_deg},
          {"harmonic2_deg", r.harmonic2_deg},
          {"hysteresis_deg", r.hysteresis_deg},
          {"hysteresis_stderr_deg", r.hysteresis_stderr_deg},
          {"arw_dpsh", r.arw_dpsh},
          {"level_noise_deg", r.level_noise_deg},
          {"chi2_per_dof", r.chi2_per_dof},
          {"increments", r.increments}};
}

template <typename T, typename ItemJson>
json array_json(const std::vector<T>& items, ItemJson item_json) {
  json out = json::array();
  for (const T& item : items) out.push_back(item_json(item));
  return out;
}

json gyro_encoder_json(const GyroEncoderResult& g) {
  return {{"delay_s", g.delay_s},
          {"stderr_s", g.stderr_s},
          {"hysteresis_deg", g.hysteresis_deg},
          {"hysteresis_stderr_deg", g.hysteresis_stderr_deg},
          {"hysteresis_estimated", g.hysteresis_estimated},
          {"r_squared", optional_number(g.r_squared)},
          {"linear", g.linearity_checked ? json(g.linear) : json(nullptr)},
          {"linearity_checked", g.linearity_checked},
          {"hysteresis_significant", g.hysteresis_significant},
          {"chi2", g.chi2},
          {"dof", g.dof},
          {"p_value", g.p_value},
          {"rates", array_json(g.rates, rate_json)},
          {"events", array_json(g.events, event_json)},
          {"runs", array_json(g.runs, heading_run_json)},
          {"notes", g.notes}};
}

json flip_json(const FlipEvent& f) {
  return {{"rate_dps", f.rate_dps},
          {"angle_deg", f.angle_deg},
          {"stair_mps", f.stair_mps},
          {"stderr_mps", f.stderr_mps},
          {"start_s", f.start_s},
          {"end_s", f.end_s},
          {"mid_s", f.mid_s},
          {"start_outer_deg", f.start_outer_deg},
          {"heading_deg", f.heading_deg},
          {"direction_en", {f.direction_east, f.direction_north}},
          {"gain_mps_per_s", f.gain_mps_per_s},
          {"bias_coeff_z_s", f.bias_coeff_z_s},
          {"bias_coeff_x_s", f.bias_coeff_x_s},
          {"delay_term_mps", f.delay_term_mps},
          {"bias_term_mps", f.bias_term_mps},
          {"normalized_residual", f.normalized_residual},
          {"vrw_mps_per_rts", f.vrw_mps_per_rts},
          {"velocity_before", line_json(f.before)},
          {"velocity_after", line_json(f.after)}};
}

json gyro_accel_json(const GyroAccelResult& g) {
  return {{"delay_s", g.delay_s},
          {"stderr_s", g.stderr_s},
          {"consistent", g.consistency_checked ? json(g.consistent) : json(nullptr)},
          {"consistency_checked", g.consistency_checked},
          {"gravity_mps2", g.gravity_mps2},
          {"bias_estimated", g.bias_estimated},
          {"accel_bias_mps2", g.accel_bias_mps2},
          {"accel_bias_stderr_mps2", g.accel_bias_stderr_mps2},
          {"accel_bias_x_mps2", g.accel_bias_x_mps2},
          {"chi2", g.chi2},
          {"dof", g.dof},
          {"p_value", g.p_value},
          {"flips", array_json(g.flips, flip_json)},
          {"notes", g.notes}};
}

}  // namespace

nlohmann::json to_json(const AnalysisResult& r) {
  json out;
  out["frames"] = {{"nav", r.frames.nav},
                   {"other", r.frames.other},
                   {"crc_errors", r.frames.crc_errors},
                   {"bytes_skipped", r.frames.bytes_skipped},
                   {"counter_gaps", r.frames.counter_gaps},
                   {"out_of_order", r.frames.out_of_order}};
  out["segments"] = {{"duration_s", r.segments.duration_s},  {"inner_runs", r.segments.inner_runs},
                     {"passes", r.segments.passes},          {"turnrounds", r.segments.turnrounds},
                     {"starts", r.segments.starts},          {"stops", r.segments.stops},
                     {"outer_moves", r.segments.outer_moves}};
  out["site"] = {{"lat_deg", r.lat_deg}, {"height_m", r.height_m}};
  if (r.gyro_encoder) {
    out["gyro_encoder"] = gyro_encoder_json(*r.gyro_encoder);
  } else {
    out["gyro_encoder"] = nullptr;
    out["gyro_encoder_reason"] = r.gyro_encoder_reason;
  }
  if (r.gyro_accel) {
    out["gyro_accel"] = gyro_accel_json(*r.gyro_accel);
  } else {
    out["gyro_accel"] = nullptr;
    out["gyro_accel_reason"] = r.gyro_accel_reason;
  }
  return out;
}

namespace {

std::string frames_summary(const AnalysisResult& r) {
  std::string s;
  s += fmt::format("frames: {} NAV, {} other, {} CRC errors, {} bytes skipped, {} counter gaps\n",
                   r.frames.nav, r.frames.other, r.frames.crc_errors, r.frames.bytes_skipped,
                   r.frames.counter_gaps);
  s += fmt::format(
      "segments: {:.1f} s, {} inner runs, {} passes, {} turn-rounds, {} starts, {} stops, "
      "{} outer moves\n",
      r.segments.duration_s, r.segments.inner_runs, r.segments.passes, r.segments.turnrounds,
      r.segments.starts, r.segments.stops, r.segments.outer_moves);
  return s;
}

std::string gyro_encoder_summary(const GyroEncoderResult& g) {
  std::string s = fmt::format("gyro-encoder delay dt_ge = {:.3f} us +- {:.3f} us\n",
                              g.delay_s * 1e6, g.stderr_s * 1e6);
  if (g.hysteresis_estimated) {
    s += fmt::format("  hysteresis h = {:.2e} deg +- {:.1e} deg ({})\n", g.hysteresis_deg,
                     g.hysteresis_stderr_deg,
                     g.hysteresis_significant ? "significant" : "not significant");
  } else {
    s += "  hysteresis not separable (fixed to 0)\n";
  }
  s += "  rate dps   stair deg     stderr deg   turn-rounds  starts/stops  residual\n";
  for (const RateStair& rs : g.rates) {
    s += fmt::format("  {:8.3f}  {:12.4e}  {:11.2e}  {:11d}  {:12d}  {:8.2f}\n", rs.rate_dps,
                     rs.stair_deg, rs.stderr_deg, rs.turnrounds, rs.starts_stops,
                     rs.normalized_residual);
  }
  if (g.linearity_checked) {
    s += fmt::format("  linearity: {} (chi2 {:.2f}, dof {}, p {:.3g}{})\n",
                     g.linear ? "linear" : "NOT LINEAR", g.chi2, g.dof, g.p_value,
                     g.r_squared ? fmt::format(", R^2 {:.6f}", *g.r_squared) : "");
  } else {
    s += "  linearity: not checked (one rate or too few groups)\n";
  }
  return s;
}

std::string gyro_accel_summary(const GyroAccelResult& a) {
  std::string s =
      fmt::format("gyro-accelerometer delay dt_ga = {:.3f} us +- {:.3f} us (g = {:.6f})\n",
                  a.delay_s * 1e6, a.stderr_s * 1e6, a.gravity_mps2);
  if (a.bias_estimated) {
    s += fmt::format("  accelerometer-bias term: b = {:.1f} ug +- {:.1f} ug\n",
                     a.accel_bias_mps2 / 9.80665e-6, a.accel_bias_stderr_mps2 / 9.80665e-6);
  } else {
    s += "  accelerometer-bias term not separable (fixed to 0)\n";
  }
  s += "  time s     angle deg  rate dps  stair m/s     stderr m/s  bias term m/s  residual\n";
  for (const FlipEvent& f : a.flips) {
    s += fmt::format("  {:9.2f}  {:9.2f}  {:8.2f}  {:12.4e}  {:10.2e}  {:12.2e}  {:8.2f}\n",
                     f.start_s, f.angle_deg, f.rate_dps, f.stair_mps, f.stderr_mps, f.bias_term_mps,
                     f.normalized_residual);
  }
  if (a.consistency_checked) {
    s += fmt::format("  flips: {} (chi2 {:.2f}, dof {}, p {:.3g})\n",
                     a.consistent ? "consistent" : "NOT CONSISTENT", a.chi2, a.dof, a.p_value);
  } else {
    s += "  flips: consistency not checked (one pair or fewer)\n";
  }
  return s;
}

}  // namespace

std::string format_summary(const AnalysisResult& r) {
  std::string s = frames_summary(r);
  s += r.gyro_encoder ? gyro_encoder_summary(*r.gyro_encoder)
                      : "gyro-encoder: not estimated: " + r.gyro_encoder_reason + "\n";
  s += r.gyro_accel ? gyro_accel_summary(*r.gyro_accel)
                    : "gyro-accelerometer: not estimated: " + r.gyro_accel_reason + "\n";
  return s;
}

}  // namespace hilt::estimation
