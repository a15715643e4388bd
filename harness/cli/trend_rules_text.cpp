#include "harness/cli/trend_rules_text.hpp"

#include <cstdio>
#include <string>

#include "harness/report/measurement_text.hpp"

namespace hilt::cli {
namespace {

// Points as 1-based numbers in time order, runs of consecutive numbers as "21-30".
std::string point_list(const std::vector<std::size_t>& points) {
  std::string text;
  for (std::size_t i = 0; i < points.size();) {
    std::size_t j = i;
    while (j + 1 < points.size() && points[j + 1] == points[j] + 1) ++j;
    if (!text.empty()) text += ", ";
    text += std::to_string(points[i] + 1);
    if (j > i) text += "-" + std::to_string(points[j] + 1);
    i = j + 1;
  }
  return text;
}

std::string index_text(const std::optional<double>& value) {
  if (!value) return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", *value);
  return text;
}

std::string limit_text(const std::optional<double>& value) {
  return value ? report::format_number(*value) : std::string("none");
}

}  // namespace

void write_trend_rules_text(std::ostream& out, const db::Trend& t) {
  if (t.points.size() < 2) return;
  const std::size_t n = t.baseline_last - t.baseline_first;
  out << "  baseline: points " << t.baseline_first + 1 << "-" << t.baseline_last << " (" << n
      << " of " << t.points.size() << (n == t.points.size() ? ", all" : "") << ")\n";
  if (t.chart.rules != db::RuleSet::kNone) {
    out << "  rules " << to_string(t.chart.rules) << ": " << t.violations.size()
        << (t.violations.size() == 1 ? " violation" : " violations") << '\n';
    for (const db::Violation& v : t.violations) {
      std::string runs;
      for (const std::size_t i : v.points)
        runs += (runs.empty() ? "" : " ") + std::to_string(t.points[i].station_run_id);
      out << "    " << v.rule << "  " << v.description << ": first at point " << v.signal + 1
          << " (run " << t.points[v.signal].station_run_id << ", " << t.points[v.signal].time_utc
          << "); points " << point_list(v.points) << " (runs " << runs << ")\n";
    }
  }
  if (t.capability) {
    const db::Capability& c = *t.capability;
    out << "  capability over the baseline's " << c.n << " points against LSL " << limit_text(c.lsl)
        << ", USL " << limit_text(c.usl) << ":\n"
        << "    Cp " << index_text(c.cp) << "  Cpk " << index_text(c.cpk) << "  (within sigma "
        << report::format_number(c.sigma_within) << ": average moving range / 1.128)\n"
        << "    Pp " << index_text(c.pp) << "  Ppk " << index_text(c.ppk) << "  (overall sigma "
        << report::format_number(c.sigma_overall) << ": sample standard deviation)\n";
  }
}

}  // namespace hilt::cli
