#include "harness/report/trend_chart.hpp"

#include <algorithm>
#include <cstdio>
#include <optional>

#include "harness/report/svg_plot.hpp"

namespace hilt::report {
namespace {

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", value);
  return text;
}

std::string title_of(const db::Trend& t) {
  std::string title = t.filter.measurement;
  if (!t.step.empty()) title += " in '" + t.step + "'";
  return title;
}

// A limit shared by every point, or nullopt.
std::optional<double> common(const db::Trend& t, std::optional<double> db::TrendPoint::*limit) {
  if (t.points.empty() || !(t.points.front().*limit)) return std::nullopt;
  const double value = *(t.points.front().*limit);
  for (const db::TrendPoint& p : t.points)
    if (!(p.*limit) || *(p.*limit) != value) return std::nullopt;
  return value;
}

// "WE2, WE4": the rules that flag some point, in order of first appearance.
std::string rule_names(const db::Trend& t) {
  std::vector<std::string> names;
  for (const db::Violation& v : t.violations)
    if (std::find(names.begin(), names.end(), v.rule) == names.end()) names.push_back(v.rule);
  std::string text;
  for (const std::string& n : names) text += (text.empty() ? "" : ", ") + n;
  return text;
}

PlotSeries horizontal(std::string label, SeriesStyle style, std::string color, double y,
                      double x_last) {
  return {std::move(label), style, std::move(color), {{1, y}, {x_last, y}}, {}};
}

}  // namespace

std::string render_trend_svg(const db::Trend& t) {
  Plot plot;
  plot.title = title_of(t);
  plot.x_label =
      "run, in time order (" +
      (t.points.empty() ? std::string("none")
                        : t.points.front().time_utc + " .. " + t.points.back().time_utc) +
      ")";
  plot.y_label = t.filter.measurement + (t.unit.empty() ? "" : " [" + t.unit + "]");
  plot.width_px = 900;
  plot.height_px = 420;
  PlotSeries in_control{"value", SeriesStyle::points, palette_color(0), {}, {}};
  PlotSeries outside{"out of control", SeriesStyle::points, "#d62728", {}, {}};
  // Points a control-chart rule flags while inside the limits (a run, a trend, a cluster).
  PlotSeries flagged{"rule " + rule_names(t), SeriesStyle::points, "#9467bd", {}, {}};
  for (std::size_t i = 0; i < t.points.size(); ++i) {
    const PlotPoint p{static_cast<double>(i + 1), t.points[i].value};
    (t.points[i].out_of_control   ? outside
     : !t.points[i].rules.empty() ? flagged
                                  : in_control)
        .points.push_back(p);
  }
  const double x_last = std::max<double>(2, static_cast<double>(t.points.size()));
  plot.series.push_back(std::move(in_control));
  if (!outside.points.empty()) plot.series.push_back(std::move(outside));
  if (!flagged.points.empty()) plot.series.push_back(std::move(flagged));
  // A baseline that is not every point is shaded: the limits come from it.
  if (t.baseline_last - t.baseline_first < t.points.size() && t.has_limits)
    plot.bands.push_back({static_cast<double>(t.baseline_first + 1) - 0.5,
                          static_cast<double>(t.baseline_last) + 0.5, "baseline"});
  if (t.has_limits) {
    plot.series.push_back(horizontal("mean", SeriesStyle::line, "#2ca02c", t.mean, x_last));
    plot.series.push_back(
        horizontal("mean +- 3 sigma", SeriesStyle::dashed_line, "#ff7f0e", t.ucl, x_last));
    plot.series.push_back(horizontal("", SeriesStyle::dashed_line, "#ff7f0e", t.lcl, x_last));
    plot.note = "n " + std::to_string(t.points.size()) + ", mean " + number(t.mean) + ", sigma " +
                number(t.sigma) + " (moving range), LCL " + number(t.lcl) + ", UCL " +
                number(t.ucl) + ", out of control " + std::to_string(t.out_of_control);
    for (const db::Violation& v : t.violations)
      plot.note += "; " + v.rule + " at point " + std::to_string(v.signal + 1);
  }
  const auto low = common(t, &db::TrendPoint::low);
  const auto high = common(t, &db::TrendPoint::high);
  if (low) plot.series.push_back(horizontal("limit", SeriesStyle::line, "#7f7f7f", *low, x_last));
  if (high)
    plot.series.push_back(
        horizontal(low ? "" : "limit", SeriesStyle::line, "#7f7f7f", *high, x_last));
  return render_svg(plot);
}

std::string render_trend_html(const db::Trend& t) {
  std::string html =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>hilt trend " +
      escape_xml(title_of(t)) +
      "</title><style>body{font-family:sans-serif;margin:24px;color:#1a1a1a}"
      "table{border-collapse:collapse;font-size:13px}th,td{border:1px solid #bbb;padding:3px "
      "8px;text-align:left}th{background:#eef0f3}td.num{text-align:right;font-family:monospace}"
      "</style></head><body>\n<h1>Trend of " +
      escape_xml(title_of(t)) + "</h1>\n<p>From " + escape_xml(t.source) + ": " +
      std::to_string(t.points.size()) + " values.</p>\n";
  if (t.has_limits) {
    html +=
        "<table><tr><th>mean</th><th>sigma (average moving range / 1.128)</th><th>sample "
        "standard deviation</th><th>LCL (mean - 3 sigma)</th><th>UCL (mean + 3 "
        "sigma)</th><th>out of control</th></tr><tr><td class=\"num\">" +
        number(t.mean) + "</td><td class=\"num\">" + number(t.sigma) + "</td><td class=\"num\">" +
        number(t.stddev) + "</td><td class=\"num\">" + number(t.lcl) + "</td><td class=\"num\">" +
        number(t.ucl) + "</td><td class=\"num\">" + std::to_string(t.out_of_control) +
        "</td></tr></table>\n";
  }
  html += "<div>" + render_trend_svg(t) + "</div>\n";
  if (!t.violations.empty()) {
    html += "<h2>Control-chart rules (" + std::string(to_string(t.chart.rules)) +
            ")</h2>\n<table><tr><th>rule</th><th>what</th><th>first at point</th><th>points</th>"
            "</tr>\n";
    for (const db::Violation& v : t.violations) {
      std::string points;
      for (const std::size_t i : v.points)
        points += (points.empty() ? "" : " ") + std::to_string(i + 1);
      html += "<tr class=\"violation\" data-rule=\"" + escape_xml(v.rule) + "\"><td>" +
              escape_xml(v.rule) + "</td><td>" + escape_xml(v.description) +
              "</td><td class=\"num\">" + std::to_string(v.signal + 1) + "</td><td>" + points +
              "</td></tr>\n";
    }
    html += "</table>\n";
  }
  if (t.capability) {
    const db::Capability& c = *t.capability;
    auto index = [](const std::optional<double>& v) { return v ? number(*v) : std::string("-"); };
    html +=
        "<h2>Capability</h2>\n<table><tr><th>n</th><th>Cp</th><th>Cpk</th><th>sigma within "
        "(average moving range / 1.128)</th><th>Pp</th><th>Ppk</th><th>sigma overall (sample "
        "standard deviation)</th></tr><tr><td class=\"num\">" +
        std::to_string(c.n) + "</td><td class=\"num\">" + index(c.cp) + "</td><td class=\"num\">" +
        index(c.cpk) + "</td><td class=\"num\">" + number(c.sigma_within) +
        "</td><td class=\"num\">" + index(c.pp) + "</td><td class=\"num\">" + index(c.ppk) +
        "</td><td class=\"num\">" + number(c.sigma_overall) + "</td></tr></table>\n";
  }
  if (t.out_of_control > 0) {
    html +=
        "<h2>Out of control</h2>\n<table><tr><th>start (UTC)</th><th>station</th><th>run</th>"
        "<th>unit</th><th>model</th><th>value</th><th>verdict</th></tr>\n";
    for (const db::TrendPoint& p : t.points) {
      if (!p.out_of_control) continue;
      html += "<tr><td>" + escape_xml(p.time_utc) + "</td><td>" + escape_xml(p.station) +
              "</td><td class=\"num\">" + std::to_string(p.station_run_id) + "</td><td>" +
              escape_xml(p.unit_serial) + "</td><td>" + escape_xml(p.unit_model) +
              "</td><td class=\"num\">" + number(p.value) + "</td><td>" +
              std::string(hilt::to_string(p.verdict)) + "</td></tr>\n";
    }
    html += "</table>\n";
  }
  html += "</body></html>\n";
  return html;
}

}  // namespace hilt::report
