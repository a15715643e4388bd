#pragma once
// The report's plots of a set of captures, drawn from what the estimation library measured: the
// heading around its turn-rounds at each rate with its fitted lines, its per-rate stairs with the
// line stair = 2·dt_ge·ω + h, and the velocity around its flips with its fitted lines. A capture
// without an estimate is drawn raw around the segmentation's own events, without fits.
#include <string>
#include <vector>

#include "estimation/result.hpp"
#include "harness/report/report_capture.hpp"
#include "harness/report/svg_plot.hpp"

namespace hilt::report {

// One plot per rate of `combined` (the captures' estimate, see combined_gyro_encoder) overlaying
// every turn-round of the captures at that rate; its note is the estimator's stair at that rate.
std::vector<Plot> turn_round_plots(const std::vector<ReportCapture>& captures,
                                   const estimation::GyroEncoderResult& combined);
// A capture without a gyro-encoder result: one plot per rate of its raw turn-rounds.
std::vector<Plot> raw_turn_round_plots(const ReportCapture& capture);

// The estimator's per-rate stairs (rates with turn-rounds) with ±1σ bars and its line, labelled
// with `source`; without an estimate, an empty plot that says so.
Plot stair_rate_plot(const estimation::GyroEncoderResult* estimate, const std::string& source);

// One plot per flip of the capture: the estimator's with its fits, else the raw outer moves.
std::vector<Plot> flip_plots(const ReportCapture& capture);

// The estimator's per-rate stairs that include turn-rounds (a rate seen only in starts and stops
// has no full stair).
std::vector<estimation::RateStair> turn_round_stairs(const estimation::GyroEncoderResult& result);

}  // namespace hilt::report
