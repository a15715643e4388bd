#pragma once
// The report's three capture sections over a set of captures of one kind (e.g. one per rate, or
// one for the whole scheme): heading around the turn-rounds, stair against rate, velocity around
// the flips, each with its explanation and its notes (the captures' stream statistics, the
// estimator's figures and notes, the reason where it has no estimate).
#include <string>
#include <vector>

#include "harness/report/report_capture.hpp"
#include "harness/report/report_data.hpp"

namespace hilt::report {

// `context` goes into the titles: "before compensation", "after compensation (verification)".
std::vector<ReportSection> capture_sections(const std::vector<ReportCapture>& captures,
                                            const std::string& context);

}  // namespace hilt::report
