// How a trend looks: a summary with the out-of-control points as text, every point as JSON.
#include <ostream>

#include "db/json_records.hpp"
#include "db/trend.hpp"
#include "harness/report/measurement_text.hpp"
#include "harness/report/record_formats.hpp"

namespace hilt::report {

using namespace hilt::db;  // the records these formats show
namespace {

using nlohmann::json;

constexpr std::size_t kListedOutOfControl = 50;

std::string with_unit(double value, const std::string& unit) {
  return format_number(value) + (unit.empty() ? "" : " " + escape_control(unit));
}

std::string describe_filters(const TrendFilter& f) {
  std::string text;
  auto add = [&](const char* name, const std::optional<std::string>& value) {
    if (value) text += std::string(text.empty() ? "" : ", ") + name + " " + escape_control(*value);
  };
  add("unit model", f.unit_model);
  add("since", f.since_utc);
  add("station", f.station);
  add("procedure", f.procedure);
  add("socket", f.socket);
  return text;
}

json point_json(const TrendPoint& p) {
  return json{{"time_utc", p.time_utc},
              {"run", p.run},
              {"socket", p.socket},
              {"station_run_id", p.station_run_id},
              {"station", p.station},
              {"unit", p.unit_serial},
              {"unit_model", p.unit_model},
              {"value", number_or_null(p.value)},
              {"low", optional_number(p.low)},
              {"high", optional_number(p.high)},
              {"verdict", to_string(p.verdict)},
              {"out_of_control", p.out_of_control},
              {"rules", p.rules}};
}

// The baseline, the rules' violations (points as 1-based numbers in time order, and their runs)
// and the capability; docs/fleet.md, "Control-chart rules".
void add_chart_json(json& head, const Trend& t) {
  head["baseline"] = {
      {"first_point", t.baseline_first + 1},
      {"last_point", t.baseline_last},
      {"n", t.baseline_last - t.baseline_first},
      {"points", t.chart.baseline_points ? json(*t.chart.baseline_points) : json(nullptr)},
      {"since", t.chart.baseline_since ? json(*t.chart.baseline_since) : json(nullptr)}};
  head["rules"] = to_string(t.chart.rules);
  json violations = json::array();
  for (const Violation& v : t.violations) {
    json points = json::array(), runs = json::array();
    for (const std::size_t i : v.points) {
      points.push_back(i + 1);
      runs.push_back(t.points[i].station_run_id);
    }
    violations.push_back({{"rule", v.rule},
                          {"description", v.description},
                          {"signal_point", v.signal + 1},
                          {"signal_run", t.points[v.signal].station_run_id},
                          {"points", std::move(points)},
                          {"runs", std::move(runs)}});
  }
  head["violations"] = std::move(violations);
  if (!t.capability) {
    head["capability"] = nullptr;
    return;
  }
  const Capability& c = *t.capability;
  head["capability"] = {{"n", c.n},
                        {"mean", c.mean},
                        {"lsl", optional_number(c.lsl)},
                        {"usl", optional_number(c.usl)},
                        {"sigma_within", c.sigma_within},
                        {"sigma_within_method", "average moving range / 1.128"},
                        {"sigma_overall", c.sigma_overall},
                        {"sigma_overall_method", "sample standard deviation (n - 1)"},
                        {"cp", optional_number(c.cp)},
                        {"cpk", optional_number(c.cpk)},
                        {"pp", optional_number(c.pp)},
                        {"ppk", optional_number(c.ppk)}};
}

}  // namespace

void write_trend_text(std::ostream& out, const Trend& t) {
  out << "trend of " << escape_control(t.filter.measurement);
  if (!t.step.empty()) out << " in step '" << escape_control(t.step) << "'";
  out << " from " << t.source;
  const std::string filters = describe_filters(t.filter);
  if (!filters.empty()) out << " (" << filters << ")";
  out << '\n';
  if (t.points.empty()) {
    out << "  no values\n";
    return;
  }
  out << "  " << t.points.size() << " values, " << t.points.front().time_utc << " .. "
      << t.points.back().time_utc << '\n';
  if (!t.has_limits) {
    out << "  value " << with_unit(t.points.front().value, t.unit)
        << " (control limits need at least two values)\n";
    return;
  }
  out << "  mean   " << with_unit(t.mean, t.unit) << '\n'
      << "  sigma  " << with_unit(t.sigma, t.unit)
      << " (average moving range / 1.128; sample standard deviation " << with_unit(t.stddev, t.unit)
      << ")\n"
      << "  limits LCL " << with_unit(t.lcl, t.unit) << "  UCL " << with_unit(t.ucl, t.unit)
      << " (mean -/+ 3 sigma)\n"
      << "  out of control: " << t.out_of_control << " of " << t.points.size() << '\n';
  std::size_t listed = 0;
  for (const TrendPoint& p : t.points) {
    if (!p.out_of_control) continue;
    if (listed++ == kListedOutOfControl) {
      out << "    ... and " << (t.out_of_control - kListedOutOfControl)
          << " more (--json lists every point)\n";
      break;
    }
    out << "    " << p.time_utc << "  " << escape_control(p.station) << " run " << p.station_run_id
        << "  unit " << escape_control(p.unit_serial) << "  " << with_unit(p.value, t.unit)
        << (p.value > t.ucl ? "  above UCL" : "  below LCL") << '\n';
  }
}

void write_trend_json(std::ostream& out, const Trend& t) {
  json head{{"measurement", t.filter.measurement},
            {"step", t.step},
            {"unit", t.unit},
            {"source", t.source},
            {"filters",
             {{"unit_model", t.filter.unit_model ? json(*t.filter.unit_model) : json(nullptr)},
              {"since", t.filter.since_utc ? json(*t.filter.since_utc) : json(nullptr)},
              {"station", t.filter.station ? json(*t.filter.station) : json(nullptr)},
              {"procedure", t.filter.procedure ? json(*t.filter.procedure) : json(nullptr)}}},
            {"n", t.points.size()},
            {"mean", t.has_limits ? json(t.mean) : json(nullptr)},
            {"sigma", t.has_limits ? json(t.sigma) : json(nullptr)},
            {"sigma_method", "average moving range / 1.128"},
            {"stddev", t.has_limits ? json(t.stddev) : json(nullptr)},
            {"lcl", t.has_limits ? json(t.lcl) : json(nullptr)},
            {"ucl", t.has_limits ? json(t.ucl) : json(nullptr)},
            {"out_of_control", t.out_of_control}};
  add_chart_json(head, t);
  // The points are written one by one: 100 000 of them never sit in one JSON value.
  std::string text = dump_json(head, -1);
  text.pop_back();  // the closing brace
  out << text << ",\"points\":[";
  for (std::size_t i = 0; i < t.points.size(); ++i)
    out << (i == 0 ? "\n" : ",\n") << dump_json(point_json(t.points[i]), -1);
  out << "]}\n";
}

}  // namespace hilt::report
