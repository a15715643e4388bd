#pragma once
// How a trend (db/trend.hpp) reads: `hilt trend` and `hilt trend --fleet`.
#include <ostream>

#include "db/trend.hpp"

namespace hilt::report {

// The summary (mean, sigma, limits) and the out-of-control points, for people.
void write_trend_text(std::ostream& out, const db::Trend& trend);
// Everything, every point included, for scripts.
void write_trend_json(std::ostream& out, const db::Trend& trend);

}  // namespace hilt::report
