#pragma once
// Results of the asynchrony estimation as plain structs (units: s, deg, deg/s, m/s, m/s^2).
// Every event keeps its time window and the fitted lines before and after it, so that a report can
// plot the heading around each turn-round and the velocity around each flip with the fits.
#include <optional>
#include <string>
#include <vector>

#include "estimation/series.hpp"

namespace hilt::estimation {

// A straight line for plotting: value(t) = level + slope * (t - t_ref_s), drawn over [from, to].
struct FitLine {
  double from_s = 0, to_s = 0;
  double level = 0, slope = 0;
};

// One inner transition (turn-round, start from rest, stop to rest) with its fitted heading step.
struct InnerEvent {
  std::string kind;                             // "turn_round", "start", "stop"
  double time_s = 0;                            // zero-rate instant (apex of a turn-round)
  double ramp_start_s = 0, ramp_end_s = 0;      // the transient that carries the step
  double window_start_s = 0, window_end_s = 0;  // the heading fit window (whole inner run)
  double rate_dps = 0;                          // plateau rate magnitude
  int dir_before = 0, dir_after = 0;            // -1, 0 (rest), +1
  double outer_deg = 0, cos_outer = 0;
  int hysteresis_change = 0;    // +1 backward->forward state, -1 forward->backward, 0 none
  double hysteresis_coeff = 0;  // c in stair = 2 w dt_ge + c h (1 for turn-rounds)
  double delay_s = 0, delay_stderr_s = 0;      // stair / (2 w): the event's step as a delay
  double step_deg = 0, step_stderr_deg = 0;    // heading after - before, raw sign
  double stair_deg = 0, stair_stderr_deg = 0;  // normalised: 2 w dt_ge + c h
  double normalized_residual = 0;              // (stair - fit) / stderr, after the cross-rate fit
  FitLine before, after;                       // heading lines (deg, deg/s), t_ref = time_s
};

// Nuisance parameters of one inner run's joint heading model.
struct HeadingRunFit {
  double start_s = 0, end_s = 0;
  double outer_deg = 0;
  double drift_dps = 0, drift_stderr_dps = 0;
  double curvature_deg = 0;  // coefficient of ((t - mid) / half span)^2
  double scale_factor = 0;   // heading change per inner radian (gyro scale-factor error)
  double harmonic1_deg = 0, harmonic2_deg = 0;  // amplitudes of the 1st / 2nd inner harmonics
  double harmonic1_phase_deg = 0;               // a sin(phi + phase)
  double hysteresis_deg = 0, hysteresis_stderr_deg = 0;  // h seen by this run's switches alone
  double arw_dpsh = 0;                                   // random walk of the heading, deg/sqrt(h)
  double level_noise_deg = 0;  // white level noise (encoder quantisation) while moving
  double chi2_per_dof = 0;
  int increments = 0;
};

struct RateStair {
  double rate_dps = 0;
  double stair_deg = 0, stderr_deg = 0;  // from turn-rounds: 2 w dt_ge + h
  int turnrounds = 0;
  int starts_stops = 0;
  double half_stair_deg = 0, half_stair_stderr_deg = 0;  // starts/stops normalised, h removed
  double fitted_deg = 0;                                 // 2 w dt_ge + h of the cross-rate fit
  double normalized_residual = 0;
};

struct GyroEncoderResult {
  double delay_s = 0, stderr_s = 0;
  double hysteresis_deg = 0, hysteresis_stderr_deg = 0;
  bool hysteresis_estimated = false;  // false: one rate and no starts/stops, h fixed to 0
  bool hysteresis_significant = false;
  std::optional<double> r_squared;  // over the per-rate stairs; none with one rate
  bool linearity_checked = false;
  bool linear = false;
  double chi2 = 0;
  int dof = 0;
  double p_value = 1;
  std::vector<RateStair> rates;
  std::vector<InnerEvent> events;  // usable events, in time order
  std::vector<HeadingRunFit> runs;
  std::vector<std::string> notes;  // events skipped and why
};

struct FlipEvent {
  double start_s = 0, end_s = 0, mid_s = 0;  // rest before, rest after, half angle
  double rate_dps = 0, angle_deg = 0;        // angle signed (outer encoder change)
  double start_outer_deg = 0;
  double heading_deg = 0;                          // body heading: the step is along x_b horizontal
  double direction_east = 0, direction_north = 0;  // unit horizontal direction of the step
  double stair_mps = 0, stderr_mps = 0;            // velocity step along that direction
  double gain_mps_per_s = 0;                       // g cos(pitch) dtheta: stair per second of dt_ga
  double bias_coeff_z_s = 0, bias_coeff_x_s = 0;   // K_z, K_x of the accelerometer-bias terms
  double delay_term_mps = 0, bias_term_mps = 0;    // the two parts of the fitted step
  double normalized_residual = 0;
  double vrw_mps_per_rts = 0;  // velocity random walk seen in the fit windows
  FitLine before, after;       // velocity lines, t_ref = mid_s
};

struct GyroAccelResult {
  double delay_s = 0, stderr_s = 0;
  double gravity_mps2 = 0;
  bool bias_estimated = false;  // the flip-direction-independent accelerometer-bias term
  double accel_bias_mps2 = 0, accel_bias_stderr_mps2 = 0;  // b_z (IMU z before the flip)
  double accel_bias_x_mps2 = 0;
  bool consistency_checked = false;
  bool consistent = false;
  double chi2 = 0;
  int dof = 0;
  double p_value = 1;
  std::vector<FlipEvent> flips;
  std::vector<std::string> notes;
};

struct SegmentSummary {
  int inner_runs = 0, passes = 0, turnrounds = 0, starts = 0, stops = 0, outer_moves = 0;
  double duration_s = 0;
};

struct AnalysisResult {
  FrameStats frames;
  SegmentSummary segments;
  double lat_deg = 0, height_m = 0;
  std::optional<GyroEncoderResult> gyro_encoder;
  std::string gyro_encoder_reason;  // why gyro_encoder is empty
  std::optional<GyroAccelResult> gyro_accel;
  std::string gyro_accel_reason;
};

}  // namespace hilt::estimation
