#include "harness/report/svg_plot.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "tests/support/text.hpp"

namespace hilt::report {
namespace {

using hilt::testing::occurrences;

using ::testing::HasSubstr;
using ::testing::Not;

constexpr double kTickTol = 1e-12;

TEST(NiceTicks, UnitIntervalInFifths) {
  const Ticks t = nice_ticks(0, 1, 5);
  EXPECT_NEAR(t.step, 0.2, kTickTol);
  ASSERT_EQ(t.values.size(), 6u);
  EXPECT_NEAR(t.values.front(), 0, kTickTol);
  EXPECT_NEAR(t.values.back(), 1, kTickTol);
}

TEST(NiceTicks, SmallRangeAcrossZeroUsesRoundSteps) {
  const Ticks t = nice_ticks(-0.0042, 0.0091, 5);
  EXPECT_NEAR(t.step, 0.002, kTickTol);
  ASSERT_GE(t.values.size(), 3u);
  EXPECT_GE(t.values.front(), -0.0042 - kTickTol);
  EXPECT_LE(t.values.back(), 0.0091 + kTickTol);
  for (double v : t.values) {
    const double k = v / t.step;
    EXPECT_NEAR(k, std::round(k), 1e-9) << v;
  }
}

TEST(NiceTicks, StepIsOneTwoOrFiveTimesAPowerOfTen) {
  for (double span : {0.37, 3.3, 47.0, 1234.0, 7.7e-6}) {
    const Ticks t = nice_ticks(10 * span, 11 * span + span, 5);
    const double mantissa = t.step / std::pow(10.0, std::floor(std::log10(t.step) + 1e-12));
    EXPECT_TRUE(std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 ||
                std::abs(mantissa - 5) < 1e-9)
        << "span " << span << " step " << t.step;
    EXPECT_GE(t.values.size(), 2u);
    EXPECT_LE(t.values.size(), 11u);
  }
}

TEST(NiceTicks, DegenerateRangesGiveTicksNotLoops) {
  EXPECT_FALSE(nice_ticks(5, 5, 5).values.empty());
  EXPECT_TRUE(nice_ticks(std::nan(""), 1, 5).values.empty());
  EXPECT_TRUE(nice_ticks(0, std::numeric_limits<double>::infinity(), 5).values.empty());
}

TEST(FormatTick, DecimalsFollowTheStep) {
  EXPECT_EQ(format_tick(0.015, 0.005), "0.015");
  EXPECT_EQ(format_tick(120, 20), "120");
  EXPECT_EQ(format_tick(-2.5, 0.5), "-2.5");
  EXPECT_EQ(format_tick(-1e-19, 0.2), "0.0");  // round-off is not "-0.0"
  EXPECT_EQ(format_tick(3e-6, 1e-6), "3e-06");
}

TEST(EscapeXml, EscapesEveryMarkupCharacter) {
  EXPECT_EQ(escape_xml("<a href='x'>&\"</a>"), "&lt;a href=&#39;x&#39;&gt;&amp;&quot;&lt;/a&gt;");
  EXPECT_EQ(escape_xml("plain µs °"), "plain µs °");
}

Plot two_point_plot() {
  Plot plot;
  plot.title = "T <1>";
  plot.x_label = "rate (°/s)";
  plot.y_label = "stair (mdeg)";
  plot.series.push_back({"data & fit", SeriesStyle::line, "#123456", {{0, 0}, {1, 1}}, {}});
  return plot;
}

TEST(RenderSvg, OneSvgElementWithEscapedTexts) {
  const std::string svg = render_svg(two_point_plot());
  EXPECT_EQ(occurrences(svg, "<svg"), 1u);
  EXPECT_EQ(occurrences(svg, "</svg>"), 1u);
  EXPECT_THAT(svg, HasSubstr("T &lt;1&gt;"));
  EXPECT_THAT(svg, HasSubstr("data &amp; fit"));
  EXPECT_THAT(svg, HasSubstr("rate (°/s)"));
  EXPECT_THAT(svg, Not(HasSubstr("<script")));
}

TEST(RenderSvg, LineEndsMapInsideThePlotBox) {
  Plot plot = two_point_plot();
  plot.width_px = 500;
  plot.height_px = 300;
  const std::string svg = render_svg(plot);
  // Polyline from the lower left to the upper right of the box (margins 74/18, 30/46).
  const std::size_t at = svg.find("points=\"");
  ASSERT_NE(at, std::string::npos);
  double x0, y0, x1, y1;
  ASSERT_EQ(std::sscanf(svg.c_str() + at, "points=\"%lf,%lf %lf,%lf", &x0, &y0, &x1, &y1), 4);
  EXPECT_GT(x0, 74);
  EXPECT_LT(x1, 500 - 18);
  EXPECT_LT(x0, x1);
  EXPECT_GT(y0, y1);  // y grows downwards in SVG
  EXPECT_GT(y1, 30);
  EXPECT_LT(y0, 300 - 46);
}

TEST(RenderSvg, NonFinitePointBreaksTheLine) {
  Plot plot = two_point_plot();
  plot.series[0].points = {{0, 0}, {1, 1}, {2, std::nan("")}, {3, 0}, {4, 2}};
  EXPECT_EQ(occurrences(render_svg(plot), "<polyline"), 2u);
}

TEST(RenderSvg, ErrorBarsDrawABarAndTwoCapsEach) {
  Plot plot;
  plot.series.push_back(
      {"stairs", SeriesStyle::error_bars, "#000", {{1, 1}, {6, 6}, {12, 12}}, {0.1, 0.2, 0.3}});
  const std::string svg = render_svg(plot);
  const std::size_t group = svg.find("<g stroke=\"#000\"");
  ASSERT_NE(group, std::string::npos);
  const std::string bars = svg.substr(group, svg.find("</g>", group) - group);
  EXPECT_EQ(occurrences(bars, "<line"), 9u);
  EXPECT_EQ(occurrences(bars, "<rect"), 3u);
}

TEST(RenderSvg, EmptyPlotSaysNoData) {
  Plot plot;
  plot.title = "nothing";
  plot.series.push_back({"empty", SeriesStyle::points, "#000", {}, {}});
  EXPECT_THAT(render_svg(plot), HasSubstr("no data"));
  EXPECT_THAT(render_svg(two_point_plot()), Not(HasSubstr("no data")));
}

TEST(RenderSvg, LegendWrapsAndGrowsTheHeight) {
  Plot one = two_point_plot();
  Plot many = two_point_plot();
  for (int i = 0; i < 12; ++i) {
    many.series.push_back({"a long legend label number " + std::to_string(i),
                           SeriesStyle::points,
                           palette_color(i),
                           {{0.5, 0.5}},
                           {}});
  }
  auto height = [](const std::string& svg) {
    double h = 0;
    std::sscanf(svg.c_str() + svg.find("height=\"") + 8, "%lf", &h);
    return h;
  };
  EXPECT_GT(height(render_svg(many)), height(render_svg(one)) + 3 * 17 - 1);
}

}  // namespace
}  // namespace hilt::report
