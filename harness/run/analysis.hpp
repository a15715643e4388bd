#pragma once
// The estimate steps' analyser: hilt::estimation on the closed capture file (the same analysis as
// `hilt analyze`, so a live run and a re-analysis give the same numbers), as named measurements.
#include "estimation/analysis.hpp"
#include "estimation/result.hpp"
#include "procedures/engine.hpp"
#include "procedures/measurements.hpp"

namespace hilt::run {

// The measurements of docs/procedures.md from an analysis result; blocks the estimators could not
// produce leave their measurements out and say why in missing_reasons.
procedures::MeasuredSet measurements_from(const estimation::AnalysisResult& result);

// Each analysis is also kept in `keep` (when given) for the run's report.
procedures::Analyser estimation_analyser(estimation::AnalysedCaptures* keep = nullptr);

}  // namespace hilt::run
