#pragma once
// The control chart of a trend (`hilt trend --svg FILE | --html FILE`): the values in time order,
// the mean, the +-3 sigma control limits (dashed), the measurement's own limits when every point
// has the same ones, and the out-of-control points in red. Self-contained: no scripts, no network.
#include <string>

#include "db/trend.hpp"

namespace hilt::report {

// One <svg> element.
std::string render_trend_svg(const db::Trend& trend);
// A whole page: the summary, the chart and the out-of-control points.
std::string render_trend_html(const db::Trend& trend);

}  // namespace hilt::report
