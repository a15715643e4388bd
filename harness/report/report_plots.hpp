#pragma once
// The report's plots of one capture: heading around the turn-rounds at each rate, stair against
// rate with the fitted line stair = 2·dt_ge·ω + h, and the velocity across the outer axis around
// each flip, each with the display fits before and after (see report_capture.hpp).
#include <optional>
#include <string>
#include <vector>

#include "harness/report/report_capture.hpp"
#include "harness/report/report_data.hpp"

namespace hilt::harness {

// The mean normalised stair of the turn-rounds at one inner rate.
struct RateStair {
  double rate_dps = 0;
  double stair_deg = 0;
  double stderr_deg = 0;  // scatter of the events when there are several, else the fits' error
  int events = 0;
};

// stair = 2·dt_ge·ω + h, and where the numbers came from (shown on the plot).
struct StairLine {
  double dt_ge_s = 0;
  double dt_ge_stderr_s = 0;
  double h_deg = 0;
  double h_stderr_deg = 0;
  std::string source;  // e.g. "estimation library" or "display fit of the points"
};

// Groups turn-rounds whose rates agree within 2 %, sorted by rate.
std::vector<RateStair> stairs_by_rate(const std::vector<TurnRoundEvent>& turn_rounds);
// Weighted least-squares line through the points; nullopt with fewer than two rates.
std::optional<StairLine> fit_stair_line(const std::vector<RateStair>& stairs);

// All turn-rounds of all the captures.
std::vector<TurnRoundEvent> all_turn_rounds(const std::vector<AnalysedCapture>& captures);

// One plot per inner rate, over the turn-rounds of all the captures.
std::vector<Plot> turn_round_plots(const std::vector<AnalysedCapture>& captures,
                                   const std::string& context);
Plot stair_rate_plot(const std::vector<RateStair>& stairs, const std::optional<StairLine>& line,
                     const std::string& context);
// One plot per flip of each capture.
std::vector<Plot> flip_plots(const std::vector<AnalysedCapture>& captures,
                             const std::string& context);

struct CaptureSectionOptions {
  std::string context;            // "before compensation", "after compensation (verification)"
  std::optional<StairLine> line;  // the estimate to draw; else a display fit of the points
  std::optional<std::vector<RateStair>> rates;  // the estimator's per-rate stairs; else the events'
};

// Three sections (turn-rounds, stair against rate, flips) over a set of captures (e.g. one per
// rate, or one for the whole scheme).
std::vector<ReportSection> capture_sections(const std::vector<AnalysedCapture>& captures,
                                            const CaptureSectionOptions& options);

}  // namespace hilt::harness
