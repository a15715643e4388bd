#pragma once
// Renders a ReportData as one self-contained HTML page: inline CSS and SVG, no scripts, no
// external resources, every string escaped.
#include <string>

#include "harness/report/report_data.hpp"

namespace hilt::report {

std::string render_report_html(const ReportData& data);

// "≤ 0.002", "≥ 1", "[-0.002, 0.002]", "= true", "" (no limit): the limit column of the table.
std::string format_limits(const Measurement& m);
// The value with its standard error when known ("3.5012e-04 ± 1.1e-07"); booleans as true/false.
std::string format_value(const Measurement& m);

}  // namespace hilt::report
