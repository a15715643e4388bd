#pragma once
// The analysis result as JSON (the shape docs/estimation.md "Output" gives, with the per-event
// detail) and as a short readable summary for a test engineer.
#include <nlohmann/json.hpp>
#include <string>

#include "estimation/result.hpp"

namespace hilt::estimation {

nlohmann::json to_json(const AnalysisResult& result);
std::string format_summary(const AnalysisResult& result);

}  // namespace hilt::estimation
