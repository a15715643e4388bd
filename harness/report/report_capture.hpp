#pragma once
// What the report plots from a capture: the columns it needs, the turn-rounds of the inner axis and
// the flips of the outer axis found from the encoder channels alone, and a display fit (a straight
// line before and after each event, the transient excluded) that gives each event's step.
//
// These are display fits for the plots: the measured values and their verdicts are the estimation
// library's, read from the results database. The normalised stair of a turn-round is signed so that
// it equals 2·ω·dt_ge + h (heading after minus before, divided by cos φ_out · (dir_after −
// dir_before)/2),
// and the velocity step of a flip gives dt_ga = Δv / (g·Δθ) (positive: the accelerometer lags), the
// conventions of docs/estimation.md and the shared samples' truth files.
#include <filesystem>
#include <string>
#include <vector>

#include "rins_io/nav_sample.hpp"
#include "rins_io/stream_parser.hpp"

namespace hilt::harness {

// The columns of a capture the report needs, angles unwrapped (continuous across 0/360).
struct CaptureSeries {
  std::vector<double> time_s;
  std::vector<double> heading_deg;    // unwrapped
  std::vector<double> vel_cross_mps;  // horizontal velocity across the outer axis (east at ENU)
  std::vector<double> inner_deg;      // unwrapped encoder angles
  std::vector<double> outer_deg;
  double lat_deg = 0;
  double height_m = 0;
  rins::LinkStats stats;
  std::size_t size() const noexcept { return time_s.size(); }
};

CaptureSeries to_capture_series(const std::vector<rins::NavSample>& samples);
// Streams the file through the one parser; throws hilt::Error naming the file.
CaptureSeries load_capture_series(const std::filesystem::path& path);

// y = level + slope·(t − t_ref) over [t0, t1].
struct LineFit {
  double t_ref = 0;
  double t0 = 0;
  double t1 = 0;
  double level = 0;
  double slope = 0;
  double level_stderr = 0;  // from the residuals (white-noise assumption: a lower bound)
  int n = 0;
  double at(double t) const noexcept { return level + slope * (t - t_ref); }
};

struct TurnRoundEvent {
  double t_s = 0;       // zero-rate instant
  double rate_dps = 0;  // magnitude of the inner rate before/after
  int dir_before = 0;   // +1 / -1
  int dir_after = 0;
  double outer_deg = 0;  // outer encoder angle during the turn-round, in [0, 360)
  double ramp_t0 = 0;    // transient excluded from the fits
  double ramp_t1 = 0;
  LineFit before;  // heading fits, t_ref = t_s
  LineFit after;
  double step_deg = 0;    // heading after minus before at t_s
  double normaliser = 0;  // 2 / (cos φ_out · (dir_after − dir_before))
  double stair_deg = 0;   // step_deg · normaliser: 2·ω·dt_ge + h
  double stair_stderr_deg = 0;
};

struct FlipEvent {
  double t_start = 0;  // outer axis moving over [t_start, t_end]
  double t_end = 0;
  double t_mid = 0;
  double angle_deg = 0;  // signed outer angle turned
  double rate_dps = 0;   // magnitude of the plateau rate
  LineFit before;        // velocity fits, t_ref = t_mid
  LineFit after;
  double step_mps = 0;  // after minus before at t_mid
  double step_stderr_mps = 0;
  double dt_ga_s = 0;  // step / (g · angle in rad)
};

struct CaptureEvents {
  std::vector<TurnRoundEvent> turn_rounds;
  std::vector<FlipEvent> flips;
  double gravity_mps2 = 0;
};

struct EventOptions {
  double fit_window_s = 5.0;      // length of each display fit window
  double margin_s = 0.3;          // kept clear of a transient on each side
  double moving_rate_dps = 0.05;  // below this an axis is at rest
  double cruise_fraction = 0.98;  // |rate| within this fraction of the plateau: cruising
  double max_turn_gap_s = 1.0;    // longest rest between the two passes of a turn-round
  int min_fit_samples = 20;
};

CaptureEvents find_capture_events(const CaptureSeries& series, const EventOptions& options = {});

// A capture file with what the report found in it.
struct AnalysedCapture {
  std::string name;  // shown in the report (the artifact path)
  CaptureSeries series;
  CaptureEvents events;
  // Where the events and their fitted lines come from: false, the report's display fits; true,
  // the estimation library's (see report_estimation.hpp).
  bool estimator_turn_rounds = false;
  bool estimator_flips = false;
  std::vector<std::string> turn_round_notes;  // shown under the plots (e.g. the estimator's notes)
  std::vector<std::string> flip_notes;
};

// Loads and analyses a capture; throws hilt::Error naming the file.
AnalysedCapture analyse_capture(const std::filesystem::path& path,
                                const EventOptions& options = {});

// Fits a line to y over the samples with t in [t0, t1]; n = 0 when there are fewer than two.
LineFit fit_line(const std::vector<double>& t, const std::vector<double>& y, double t0, double t1,
                 double t_ref);

}  // namespace hilt::harness
