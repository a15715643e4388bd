#pragma once
// `hilt trend` in text, after the chart's summary: the baseline, each control-chart rule violation
// with the points (and runs) involved, and the capability indices with n and the sigma methods.
#include <ostream>

#include "db/trend.hpp"

namespace hilt::cli {

void write_trend_rules_text(std::ostream& out, const db::Trend& trend);

}  // namespace hilt::cli
