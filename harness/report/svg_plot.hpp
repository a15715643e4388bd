#pragma once
// A small SVG plotting helper for the run report: one x-y plot with axes, round-number ticks,
// labels, polylines, points, error bars, shaded x-bands and a legend. Output is inline SVG text
// (no scripts, no external resources); every string is escaped.
#include <string>
#include <string_view>
#include <vector>

namespace hilt::report {

struct PlotPoint {
  double x = 0;
  double y = 0;
};

enum class SeriesStyle { line, dashed_line, points, error_bars };

struct PlotSeries {
  std::string label;  // legend text; empty: no legend entry
  SeriesStyle style = SeriesStyle::line;
  std::string color = "#1f77b4";  // CSS colour
  std::vector<PlotPoint> points;  // non-finite points are skipped (a line breaks there)
  std::vector<double> y_err;      // error_bars only: half-length of each bar, same size as points
};

// A shaded interval of x (e.g. a transient excluded from the fits).
struct PlotBand {
  double x0 = 0;
  double x1 = 0;
  std::string label;
};

struct Plot {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<PlotSeries> series;
  std::vector<PlotBand> bands;
  std::string note;  // one line under the plot (e.g. the fitted numbers)
  int width_px = 550;
  int height_px = 340;
  bool include_zero_y = false;  // extend the y range to show y = 0
  bool include_zero_x = false;
};

struct Ticks {
  std::vector<double> values;
  double step = 1;
};

// Ticks at 1, 2 or 5 times a power of ten covering [lo, hi], about `target_count` of them.
Ticks nice_ticks(double lo, double hi, int target_count = 5);
// A tick label with just enough decimals for `step` ("0.015", "120", "-2.5"); never "-0".
std::string format_tick(double value, double step);
// Escapes &, <, >, " and ' for XML/HTML text and attribute values.
std::string escape_xml(std::string_view text);

// The plot as one <svg> element. A plot without finite data shows "no data".
std::string render_svg(const Plot& plot);

// Colours that stay distinct on white and in grey print.
const std::string& palette_color(std::size_t index);

}  // namespace hilt::report
