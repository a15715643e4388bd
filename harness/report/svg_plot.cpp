#include "harness/report/svg_plot.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <utility>

namespace hilt::report {
namespace {

constexpr double kMarginLeft = 74;
constexpr double kMarginRight = 18;
constexpr double kMarginTop = 30;
constexpr double kMarginBottom = 46;
constexpr double kLegendRowHeight = 17;
constexpr double kNoteHeight = 18;
constexpr double kCharWidth = 6.6;  // approximate width of a 12 px sans-serif character

std::string num(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2f", value);
  return buffer;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool valid() const { return lo <= hi; }
  // Pads by a fraction of the span; a zero span becomes a small interval around the value.
  void pad(double fraction) {
    double span = hi - lo;
    if (span <= 0) span = std::max(std::abs(lo) * 0.1, 1e-12);
    lo -= span * fraction;
    hi += span * fraction;
  }
};

struct Frame {
  double x0, x1, y0, y1;            // data range
  double left, right, top, bottom;  // pixel box
  double px(double x) const { return left + (x - x0) / (x1 - x0) * (right - left); }
  double py(double y) const { return bottom - (y - y0) / (y1 - y0) * (bottom - top); }
};

struct LegendEntry {
  std::string label;
  SeriesStyle style;
  std::string color;
};

// Legend rows that fit the width; each entry is a swatch and its text.
std::vector<std::vector<LegendEntry>> legend_rows(const std::vector<LegendEntry>& entries,
                                                  double width) {
  std::vector<std::vector<LegendEntry>> rows;
  double used = width;
  for (const LegendEntry& e : entries) {
    const double w = 34 + kCharWidth * static_cast<double>(e.label.size());
    if (rows.empty() || used + w > width) {
      rows.emplace_back();
      used = 0;
    }
    rows.back().push_back(e);
    used += w;
  }
  return rows;
}

void draw_swatch(std::string& out, const LegendEntry& e, double x, double y) {
  const std::string color = escape_xml(e.color);
  switch (e.style) {
    case SeriesStyle::line:
    case SeriesStyle::dashed_line:
      out += "<line x1=\"" + num(x) + "\" y1=\"" + num(y) + "\" x2=\"" + num(x + 22) + "\" y2=\"" +
             num(y) + "\" stroke=\"" + color + "\" stroke-width=\"2\"" +
             (e.style == SeriesStyle::dashed_line ? " stroke-dasharray=\"6 3\"" : "") + "/>";
      break;
    case SeriesStyle::points:
      out += "<circle cx=\"" + num(x + 11) + "\" cy=\"" + num(y) + "\" r=\"2.5\" fill=\"" + color +
             "\"/>";
      break;
    case SeriesStyle::error_bars:
      out += "<line x1=\"" + num(x + 11) + "\" y1=\"" + num(y - 6) + "\" x2=\"" + num(x + 11) +
             "\" y2=\"" + num(y + 6) + "\" stroke=\"" + color + "\" stroke-width=\"1.5\"/>";
      out += "<rect x=\"" + num(x + 8) + "\" y=\"" + num(y - 3) +
             "\" width=\"6\" height=\"6\" fill=\"" + color + "\"/>";
      break;
  }
}

// One polyline per run of finite points.
void draw_lines(std::string& out, const PlotSeries& s, const Frame& f) {
  const std::string color = escape_xml(s.color);
  std::string pts;
  auto flush = [&] {
    if (!pts.empty()) {
      out += "<polyline fill=\"none\" stroke=\"" + color + "\" stroke-width=\"2\"" +
             (s.style == SeriesStyle::dashed_line ? " stroke-dasharray=\"6 3\"" : "") +
             " points=\"" + pts + "\"/>";
    }
    pts.clear();
  };
  for (const PlotPoint& p : s.points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) {
      flush();
      continue;
    }
    if (!pts.empty()) pts += ' ';
    pts += num(f.px(p.x)) + "," + num(f.py(p.y));
  }
  flush();
}

void draw_points(std::string& out, const PlotSeries& s, const Frame& f) {
  out += "<g fill=\"" + escape_xml(s.color) + "\" fill-opacity=\"0.75\">";
  for (const PlotPoint& p : s.points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    out += "<circle cx=\"" + num(f.px(p.x)) + "\" cy=\"" + num(f.py(p.y)) + "\" r=\"2\"/>";
  }
  out += "</g>";
}

void draw_error_bars(std::string& out, const PlotSeries& s, const Frame& f) {
  const std::string color = escape_xml(s.color);
  out += "<g stroke=\"" + color + "\" fill=\"" + color + "\" stroke-width=\"1.5\">";
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const PlotPoint& p = s.points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    const double err = i < s.y_err.size() && std::isfinite(s.y_err[i]) ? s.y_err[i] : 0;
    const double x = f.px(p.x);
    const double ya = f.py(p.y - err), yb = f.py(p.y + err);
    out += "<line x1=\"" + num(x) + "\" y1=\"" + num(ya) + "\" x2=\"" + num(x) + "\" y2=\"" +
           num(yb) + "\"/>";
    out += "<line x1=\"" + num(x - 5) + "\" y1=\"" + num(ya) + "\" x2=\"" + num(x + 5) +
           "\" y2=\"" + num(ya) + "\"/>";
    out += "<line x1=\"" + num(x - 5) + "\" y1=\"" + num(yb) + "\" x2=\"" + num(x + 5) +
           "\" y2=\"" + num(yb) + "\"/>";
    out += "<rect x=\"" + num(x - 3.5) + "\" y=\"" + num(f.py(p.y) - 3.5) +
           "\" width=\"7\" height=\"7\"/>";
  }
  out += "</g>";
}

void draw_series(std::string& out, const PlotSeries& s, const Frame& f) {
  switch (s.style) {
    case SeriesStyle::line:
    case SeriesStyle::dashed_line:
      draw_lines(out, s, f);
      break;
    case SeriesStyle::points:
      draw_points(out, s, f);
      break;
    case SeriesStyle::error_bars:
      draw_error_bars(out, s, f);
      break;
  }
}

// The data range of a plot (every point and error bar, the bands within it, zero when asked),
// padded; nullopt without finite data.
std::optional<std::pair<Range, Range>> data_ranges(const Plot& plot) {
  Range xr, yr;
  for (const PlotSeries& s : plot.series) {
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      const PlotPoint& p = s.points[i];
      if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
      xr.add(p.x);
      const double err =
          s.style == SeriesStyle::error_bars && i < s.y_err.size() && std::isfinite(s.y_err[i])
              ? s.y_err[i]
              : 0;
      yr.add(p.y - err);
      yr.add(p.y + err);
    }
  }
  if (!xr.valid() || !yr.valid()) return std::nullopt;
  for (const PlotBand& b : plot.bands) {
    xr.add(std::max(b.x0, xr.lo));
    xr.add(std::min(b.x1, xr.hi));
  }
  if (plot.include_zero_x) xr.add(0);
  if (plot.include_zero_y) yr.add(0);
  xr.pad(0.03);
  yr.pad(0.08);
  return std::pair{xr, yr};
}

// The <svg> start tag, the title and the white background.
std::string svg_open(const Plot& plot, double width, double total_height) {
  std::string out = "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" width=\"" +
                    num(width) + "\" height=\"" + num(total_height) + "\" viewBox=\"0 0 " +
                    num(width) + " " + num(total_height) +
                    "\" font-family=\"sans-serif\" font-size=\"12\" role=\"img\">";
  out += "<title>" + escape_xml(plot.title) + "</title>";
  out += "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>";
  out += "<text x=\"" + num(width / 2) + "\" y=\"18\" text-anchor=\"middle\" font-size=\"13\" " +
         "font-weight=\"bold\">" + escape_xml(plot.title) + "</text>";
  return out;
}

void draw_bands(std::string& out, const std::vector<PlotBand>& bands, const Frame& f) {
  for (const PlotBand& b : bands) {
    const double a = f.px(std::clamp(b.x0, f.x0, f.x1));
    const double c = f.px(std::clamp(b.x1, f.x0, f.x1));
    if (c <= a) continue;
    out += "<rect x=\"" + num(a) + "\" y=\"" + num(f.top) + "\" width=\"" + num(c - a) +
           "\" height=\"" + num(f.bottom - f.top) + "\" fill=\"#e8e8e8\"/>";
    if (!b.label.empty()) {
      out += "<text x=\"" + num((a + c) / 2) + "\" y=\"" + num(f.top + 12) +
             "\" text-anchor=\"middle\" font-size=\"10\" fill=\"#666\">" + escape_xml(b.label) +
             "</text>";
    }
  }
}

// Grid lines at the ticks, the y = 0 line when it is inside, and the tick labels.
void draw_grid(std::string& out, const Frame& f, const Ticks& xt, const Ticks& yt) {
  out += "<g stroke=\"#dddddd\" stroke-width=\"1\">";
  for (double x : xt.values) {
    out += "<line x1=\"" + num(f.px(x)) + "\" y1=\"" + num(f.top) + "\" x2=\"" + num(f.px(x)) +
           "\" y2=\"" + num(f.bottom) + "\"/>";
  }
  for (double y : yt.values) {
    out += "<line x1=\"" + num(f.left) + "\" y1=\"" + num(f.py(y)) + "\" x2=\"" + num(f.right) +
           "\" y2=\"" + num(f.py(y)) + "\"/>";
  }
  out += "</g>";
  if (f.y0 < 0 && f.y1 > 0) {
    out += "<line x1=\"" + num(f.left) + "\" y1=\"" + num(f.py(0)) + "\" x2=\"" + num(f.right) +
           "\" y2=\"" + num(f.py(0)) + "\" stroke=\"#999\" stroke-width=\"1\"/>";
  }
  out += "<g fill=\"#222\">";
  for (double x : xt.values) {
    out += "<text x=\"" + num(f.px(x)) + "\" y=\"" + num(f.bottom + 15) +
           "\" text-anchor=\"middle\">" + escape_xml(format_tick(x, xt.step)) + "</text>";
  }
  for (double y : yt.values) {
    out += "<text x=\"" + num(f.left - 5) + "\" y=\"" + num(f.py(y) + 4) +
           "\" text-anchor=\"end\">" + escape_xml(format_tick(y, yt.step)) + "</text>";
  }
  out += "</g>";
}

// Bands, grid, ticks and series inside the box of f, its data range set from `ranges`.
void draw_data(std::string& out, const Plot& plot, const std::pair<Range, Range>& ranges,
               Frame& f) {
  f.x0 = ranges.first.lo;
  f.x1 = ranges.first.hi;
  f.y0 = ranges.second.lo;
  f.y1 = ranges.second.hi;
  draw_bands(out, plot.bands, f);
  const Ticks xt = nice_ticks(f.x0, f.x1, std::max(2, static_cast<int>(plot.width_px / 110)));
  const Ticks yt = nice_ticks(f.y0, f.y1, 5);
  draw_grid(out, f, xt, yt);
  // The range covers every point and bar, so nothing is drawn outside the box.
  for (const PlotSeries& s : plot.series) draw_series(out, s, f);
}

void draw_axis_labels(std::string& out, const Plot& plot, const Frame& f, double plot_height) {
  out += "<text x=\"" + num((f.left + f.right) / 2) + "\" y=\"" + num(plot_height - 10) +
         "\" text-anchor=\"middle\">" + escape_xml(plot.x_label) + "</text>";
  const double ymid = (f.top + f.bottom) / 2;
  out += "<text x=\"14\" y=\"" + num(ymid) +
         "\" text-anchor=\"middle\" transform=\"rotate(-90 14 " + num(ymid) + ")\">" +
         escape_xml(plot.y_label) + "</text>";
}

// The legend rows under the plot, then the note.
void draw_legend_and_note(std::string& out, const std::vector<std::vector<LegendEntry>>& rows,
                          const std::string& note, const Frame& f, double plot_height) {
  double y = plot_height + kLegendRowHeight / 2;
  for (const auto& row : rows) {
    double x = f.left;
    for (const LegendEntry& e : row) {
      draw_swatch(out, e, x, y - 4);
      out +=
          "<text x=\"" + num(x + 28) + "\" y=\"" + num(y) + "\">" + escape_xml(e.label) + "</text>";
      x += 34 + kCharWidth * static_cast<double>(e.label.size());
    }
    y += kLegendRowHeight;
  }
  if (!note.empty()) {
    out += "<text x=\"" + num(f.left) + "\" y=\"" + num(y + 2) + "\" fill=\"#333\">" +
           escape_xml(note) + "</text>";
  }
}

}  // namespace

Ticks nice_ticks(double lo, double hi, int target_count) {
  Ticks ticks;
  if (!std::isfinite(lo) || !std::isfinite(hi)) return ticks;
  if (hi < lo) std::swap(lo, hi);
  double span = hi - lo;
  if (span <= 0) span = std::max(std::abs(lo), 1.0);
  const double raw = span / std::max(target_count, 1);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / magnitude;
  const double factor = norm < 1.5 ? 1 : norm < 3 ? 2 : norm < 7 ? 5 : 10;
  ticks.step = factor * magnitude;
  const double first = std::ceil(lo / ticks.step - 1e-9);
  for (double k = first; k * ticks.step <= hi + ticks.step * 1e-9; k += 1) {
    ticks.values.push_back(k * ticks.step);
    if (ticks.values.size() > 100) break;  // guards against a degenerate range
  }
  return ticks;
}

std::string format_tick(double value, double step) {
  if (std::abs(value) < step * 1e-6) value = 0;  // no "-0" or 1e-19 from round-off
  char buffer[32];
  const double max_abs = std::max(std::abs(value), step);
  if (step <= 0 || !std::isfinite(step) || max_abs >= 1e6 || step < 1e-5) {
    std::snprintf(buffer, sizeof buffer, "%.3g", value);
  } else {
    const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
    std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  }
  return buffer;
}

std::string escape_xml(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

const std::string& palette_color(std::size_t index) {
  static const std::array<std::string, 8> kPalette = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                                      "#9467bd", "#8c564b", "#e377c2", "#17becf"};
  return kPalette[index % kPalette.size()];
}

std::string render_svg(const Plot& plot) {
  const auto ranges = data_ranges(plot);
  std::vector<LegendEntry> legend;
  for (const PlotSeries& s : plot.series) {
    if (!s.label.empty()) legend.push_back({s.label, s.style, s.color});
  }
  const double width = plot.width_px;
  const auto rows = legend_rows(legend, width - kMarginLeft - kMarginRight);
  const double plot_height = plot.height_px;
  const double total_height = plot_height + static_cast<double>(rows.size()) * kLegendRowHeight +
                              (plot.note.empty() ? 0 : kNoteHeight) + 4;

  std::string out = svg_open(plot, width, total_height);
  Frame f{0, 1, 0, 1, kMarginLeft, width - kMarginRight, kMarginTop, plot_height - kMarginBottom};
  out += "<rect x=\"" + num(f.left) + "\" y=\"" + num(f.top) + "\" width=\"" +
         num(f.right - f.left) + "\" height=\"" + num(f.bottom - f.top) +
         "\" fill=\"#fcfcfc\" stroke=\"#444\"/>";
  if (ranges) {
    draw_data(out, plot, *ranges, f);
  } else {
    out += "<text x=\"" + num((f.left + f.right) / 2) + "\" y=\"" + num((f.top + f.bottom) / 2) +
           "\" text-anchor=\"middle\" fill=\"#888\">no data</text>";
  }
  draw_axis_labels(out, plot, f, plot_height);
  draw_legend_and_note(out, rows, plot.note, f, plot_height);
  out += "</svg>";
  return out;
}

}  // namespace hilt::report
