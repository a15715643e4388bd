#pragma once
// One capture as the report plots it: the estimation library's series, segmentation and result
// from one parse of the file (the report finds no events of its own), the events it draws, and
// the data around them.
//
// Conventions (docs/estimation.md, the shared samples' truth files): the normalised stair of a
// turn-round is (heading after − before) · 2 / (cos φ_out · (dir_after − dir_before)), which is
// 2·ω·dt_ge + h whatever the reversal's direction; the velocity of a flip is taken along the
// estimator's step direction (horizontal, across the outer axis) and its step is g·Δθ·dt_ga plus
// an accelerometer-bias term.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "estimation/analysis.hpp"
#include "harness/report/svg_plot.hpp"

namespace hilt::report {

struct ReportCapture {
  std::string name;  // shown in the report (the artifact path)
  estimation::CaptureAnalysis analysis;
  const estimation::CaptureSeries& series() const noexcept { return analysis.series; }
  const estimation::AnalysisResult& result() const noexcept { return analysis.result; }
};

// The reason a series without NAV frames has no estimates.
inline constexpr const char* kNoFramesReason = "no NAV frames in the capture";

// Estimation's analysis of the series (empty: no estimates, kNoFramesReason).
ReportCapture analyse_for_report(estimation::CaptureSeries series, std::string name);
// Reads the file once and analyses it; throws hilt::Error naming the file when it cannot be read.
ReportCapture load_report_capture(const std::filesystem::path& path, std::string name);

// The estimator's gyro-encoder result over a set of captures: a capture's own when only one has
// one, else the estimator's cross-rate fit (estimation::fit_across_rates) over all their events;
// nullopt when none has one.
std::optional<estimation::GyroEncoderResult> combined_gyro_encoder(
    const std::vector<ReportCapture>& captures);

// A segmentation turn-round drawn without an estimate: its rate (mean of the plateaus), outer
// angle and normaliser 2 / (cos φ_out · (dir_after − dir_before)).
struct RawTurnRound {
  const estimation::InnerTransition* transition = nullptr;
  double rate_dps = 0;
  double outer_deg = 0;
  double normaliser = 0;
};

// What is drawn of a capture. With a gyro-encoder result: its turn-rounds (the inner events that
// reverse the rate), in time order; without one: the segmentation's turn-rounds that can be
// normalised (|cos φ_out| at least the estimator's minimum). With a gyro-accelerometer result:
// its flips; without one: the segmentation's outer moves as large as the estimator's flips
// (indices into segmentation.outer_moves).
std::vector<const estimation::InnerEvent*> estimated_turn_rounds(const ReportCapture& capture);
std::vector<RawTurnRound> raw_turn_rounds(const ReportCapture& capture);
std::vector<std::size_t> raw_flips(const ReportCapture& capture);
std::size_t plotted_turn_rounds(const ReportCapture& capture);
std::size_t plotted_flips(const ReportCapture& capture);

// A fitted line of the estimator at time t; t_ref is the event's (time_s of an inner event, mid_s
// of a flip).
double line_at(const estimation::FitLine& line, double t_ref, double t) noexcept;
// Heading change from ref_deg the shorter way round (headings wrap at 0/360).
double heading_change_deg(double heading_deg, double ref_deg) noexcept;

using PointValue = std::function<double(const estimation::NavPoint&)>;
// Bin means of value(point) over the points with time in [t0, t1], at most `bins` bins, mapped to
// (t − t_ref, scale · value): a plot of an event's window without thousands of points.
std::vector<PlotPoint> binned(const std::vector<estimation::NavPoint>& points, double t0, double t1,
                              double t_ref, double scale, int bins, const PointValue& value);

}  // namespace hilt::report
