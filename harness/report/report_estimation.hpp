#pragma once
// Puts the estimation library's events, fitted lines and per-rate stairs into the report's plot
// types, so that the plots show the estimator's own fits and the stair line is its dt_ge and h.
#include <optional>
#include <vector>

#include "estimation/result.hpp"
#include "harness/report/report_capture.hpp"
#include "harness/report/report_plots.hpp"

namespace hilt::harness {

// The turn-rounds (not the starts and stops) and the flips of an analysis.
CaptureEvents events_from_analysis(const estimation::AnalysisResult& result);
// dt_ge and h with their errors; nullopt without a gyro-encoder result.
std::optional<StairLine> stair_line_from_analysis(const estimation::AnalysisResult& result);
std::vector<RateStair> rate_stairs_from_analysis(const estimation::AnalysisResult& result);

}  // namespace hilt::harness
