#include "harness/report/report_html.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "report_test_support.hpp"
#include "tests/support/text.hpp"

namespace hilt::report {
namespace {

using hilt::testing::occurrences;

namespace fs = std::filesystem;
using namespace test_support;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr double kPi = 3.14159265358979323846;

// A report with the shapes and magnitudes of a real acceptance run (paper's delays).
ReportData synthetic_report() {
  ReportData d;
  d.title = "hilt run 42 \u2014 unit SN-0007";
  d.generated_utc = "2026-12-12T23:10:00Z";
  d.generator = "hilt 0.1.0 (abc123def456)";
  d.trace = {"42",
             "SN-0007",
             "RINS-2A",
             "sim-default",
             "in-process simulated rig",
             std::string(64, 'a'),
             "acceptance",
             "1.0",
             std::string(64, 'b'),
             "0.1.0",
             "abc123def456",
             "lab-pc",
             "O'Brien <ops>",
             "2026-12-12T22:00:00Z",
             "2026-12-12T22:00:09Z",
             "failed",
             "limit dt_ge_verify failed"};
  d.steps = {{0, "attitude ENU", "passed", "22:00:00", "22:00:01", ""},
             {1, "scheme 1 °/s", "done", "22:00:01", "22:00:03", ""},
             {2, "estimate", "passed", "22:00:03", "22:00:04", ""},
             {3, "verify", "failed", "22:00:04", "22:00:09", "residual too large"}};
  d.measurements = {
      {2, "estimate", {"dt_ge", 3.5012e-4, "s", -2e-3, 2e-3, {}, 1.1e-7, {}, {}, Verdict::kPass}},
      {2, "estimate", {"linear", 1, "", {}, {}, true, {}, {}, {}, Verdict::kPass}},
      {2,
       "estimate",
       {"hysteresis_deg", 1.2e-6, "deg", {}, 1e-4, {}, 3e-6, {}, {}, Verdict::kPass}},
      {3, "verify", {"dt_ge_verify", 2.5e-5, "s", -1e-5, 1e-5, {}, 1e-7, {}, {}, Verdict::kFail}},
      {3, "verify", {"frames", 189932, "", {}, {}, {}, {}, {}, {}, Verdict::kNone}}};
  d.artifacts = {{"capture", "runs/42/capture.rins", 17093880, std::string(64, 'c')},
                 {"report", "runs/42/report.html", 0, ""}};

  ReportSection heading{"Heading around the turn-rounds", "Synthetic stairs.", {}, {"a note"}};
  for (double rate : {1.0, 6.0, 12.0}) {
    Plot p;
    p.title = "turn-rounds at " + std::to_string(static_cast<int>(rate)) + " °/s";
    p.x_label = "time from turn-round (s)";
    p.y_label = "heading change (mdeg)";
    PlotSeries data{"data", SeriesStyle::points, palette_color(0), {}, {}};
    PlotSeries before{"fit before", SeriesStyle::dashed_line, "#000", {}, {}};
    PlotSeries after{"fit after", SeriesStyle::dashed_line, "#d62728", {}, {}};
    const double stair_mdeg = 2 * rate * 3.5e-4 * 1e3;
    for (int i = -100; i <= 100; ++i) {
      const double t = i * 0.05;
      data.points.push_back({t, (t > 0 ? stair_mdeg : 0) + 0.02 * std::sin(7.0 * t)});
    }
    before.points = {{-5, 0}, {0, 0}};
    after.points = {{0, stair_mdeg}, {5, stair_mdeg}};
    p.series = {data, before, after};
    p.bands = {{-0.2, 0.2, "ramp"}};
    heading.plots.push_back(p);
  }
  ReportSection stair{"Stair against rate", "", {}, {}};
  Plot sp;
  sp.title = "stair = 2·dt_ge·ω + h";
  sp.x_label = "inner rate (°/s)";
  sp.y_label = "stair (mdeg)";
  sp.include_zero_x = sp.include_zero_y = true;
  sp.series = {{"stairs",
                SeriesStyle::error_bars,
                "#1f77b4",
                {{1, 0.7}, {6, 4.2}, {12, 8.4}},
                {0.05, 0.05, 0.05}},
               {"fit", SeriesStyle::line, "#d62728", {{0, 0}, {12, 8.4}}, {}}};
  sp.note = "dt_ge = 350.1 µs ± 0.1 µs, h = 0.001 mdeg";
  stair.plots.push_back(sp);
  ReportSection flips{"East velocity around the outer flips", "", {}, {}};
  Plot fp;
  fp.title = "flip +180°";
  fp.x_label = "time from flip (s)";
  fp.y_label = "east velocity (m/s)";
  PlotSeries v{"data", SeriesStyle::line, "#2ca02c", {}, {}};
  for (int i = -200; i <= 200; ++i) {
    const double t = i * 0.05;
    v.points.push_back({t, t < -3 ? 0 : t > 3 ? 0.016 : 0.008 * (1 - std::cos(kPi * (t + 3) / 6))});
  }
  fp.series = {v};
  fp.bands = {{-3.15, 3.15, "flip"}};
  flips.plots.push_back(fp);
  d.sections = {heading, stair, flips};
  d.warnings = {"verification capture: synthetic"};
  return d;
}

TEST(FormatLimits, EveryLimitShape) {
  Measurement m;
  EXPECT_EQ(format_limits(m), "");
  m.high = 2e-3;
  EXPECT_EQ(format_limits(m), "<= 0.002");
  m.low = -2e-3;
  EXPECT_EQ(format_limits(m), "|x| <= 0.002");
  m.low = 1e-3;
  EXPECT_EQ(format_limits(m), "[0.001, 0.002]");
  m.high.reset();
  EXPECT_EQ(format_limits(m), ">= 0.001");
  m.expected = true;
  EXPECT_EQ(format_limits(m), "= true");
}

TEST(FormatValue, BooleansAndStandardErrors) {
  Measurement m;
  m.value = 3.5012e-4;
  EXPECT_EQ(format_value(m), "0.00035012");
  m.std_error = 1.1e-7;
  EXPECT_EQ(format_value(m), "0.00035012 \u00b1 1.1e-07");
  Measurement b;
  b.expected = true;
  b.value = 0;
  EXPECT_EQ(format_value(b), "false");
  b.value = std::nan("");
  EXPECT_EQ(format_value(b), "NaN");
}

TEST(RenderReportHtml, HasEveryBlockAndEveryRow) {
  const ReportData d = synthetic_report();
  const std::string html = render_report_html(d);
  EXPECT_THAT(html, HasSubstr("<!DOCTYPE html>"));
  EXPECT_EQ(occurrences(html, "<svg"), 5u);  // three heading plots, stair plot, one flip
  EXPECT_EQ(occurrences(html, "<td class=\"pass\">PASS</td>"), 3u);
  EXPECT_EQ(occurrences(html, "<td class=\"fail\">FAIL</td>"), 1u);
  EXPECT_EQ(occurrences(html, "<td class=\"none\">data</td>"), 1u);
  EXPECT_THAT(html, HasSubstr("banner failed"));
  EXPECT_THAT(html, HasSubstr("FAILED"));
  EXPECT_THAT(html, HasSubstr(std::string(64, 'b')));  // procedure sha256
  EXPECT_THAT(html, HasSubstr(std::string(64, 'c')));  // artifact sha256
  EXPECT_THAT(html, HasSubstr("abc123def456"));
  EXPECT_THAT(html, HasSubstr("runs/42/capture.rins"));
  EXPECT_THAT(html, HasSubstr("17093880"));
  EXPECT_THAT(html, HasSubstr("3 limits passed, 1 failed, 1 values without limits"));
  EXPECT_THAT(html, HasSubstr("|x| &lt;= 1e-05"));
  EXPECT_THAT(html, HasSubstr("residual too large"));
}

TEST(RenderReportHtml, EscapesHostileTextAndLoadsNothingExternal) {
  ReportData d = synthetic_report();
  d.trace.operator_name = "<script>alert(1)</script>";
  d.trace.reason = "\"><img src=x onerror=alert(2)>";
  d.measurements[0].measurement.name = "a<b>&c";
  d.sections[0].plots[0].title = "<script>x</script>";
  const std::string html = render_report_html(d);
  EXPECT_THAT(html, Not(HasSubstr("<script")));
  EXPECT_THAT(html, Not(HasSubstr("<img")));
  EXPECT_THAT(html, HasSubstr("&lt;script&gt;alert(1)&lt;/script&gt;"));
  EXPECT_THAT(html, HasSubstr("a&lt;b&gt;&amp;c"));
  EXPECT_THAT(html, HasSubstr("&quot;&gt;&lt;img src=x"));
  const std::string plain = render_report_html(synthetic_report());
  for (const char* external : {"src=", "href=", "url(", "<link", "@import", "<iframe", "<script"}) {
    EXPECT_THAT(plain, Not(HasSubstr(external))) << external;
  }
}

TEST(RenderReportHtml, EmptyReportStillRenders) {
  ReportData d;
  d.title = "empty";
  const std::string html = render_report_html(d);
  EXPECT_THAT(html, HasSubstr("No measurements recorded."));
  EXPECT_THAT(html, HasSubstr("No artifacts recorded."));
  EXPECT_THAT(html, HasSubstr("UNKNOWN"));
  EXPECT_THAT(html, HasSubstr("</html>"));
}

// ---- Rendering in headless Chromium ----

TEST(RenderReportHtml, ChromiumScreenshotShowsTablesPlotsAndVerdictColours) {
  if (!chromium_available()) {
    GTEST_SKIP() << "/usr/bin/chromium not installed (scripts/dev set-up installs it): "
                    "screenshot check skipped";
  }
  const fs::path dir = fs::path(HILT_BINARY_DIR) / "test-output" / "report_html_test";
  fs::create_directories(dir / "profile");
  const fs::path report_html = dir / "synthetic-report.html";
  const fs::path blank_html = dir / "blank.html";
  std::ofstream(report_html) << render_report_html(synthetic_report());
  std::ofstream(blank_html)
      << "<!DOCTYPE html><html><body style=\"background:#fff\"></body></html>";

  ASSERT_TRUE(screenshot(blank_html, dir / "blank.png", dir / "profile"))
      << "chromium failed; see " << dir / "profile" / "chromium.log";
  ASSERT_TRUE(screenshot(report_html, dir / "synthetic-report.png", dir / "profile"))
      << "chromium failed; see " << dir / "profile" / "chromium.log";

  const PixelCounts blank = count_pixels(dir / "blank.png");
  const PixelCounts report = count_pixels(dir / "synthetic-report.png");
  ASSERT_EQ(report.width, 1200);
  ASSERT_EQ(report.height, 3000);
  const double area = 1200.0 * 3000.0;
  // The counter sees nothing in a blank page, and a lot in the report: text, tables and plots.
  EXPECT_LT(blank.non_white, 100) << "blank render is not white";
  EXPECT_GT(report.non_white / area, 0.02) << report.non_white << " non-white pixels";
  // The verdict colours are there: three pass cells, one fail cell, the FAILED banner.
  EXPECT_GT(report.pass_green, 3 * 200) << "pass cells not rendered green";
  EXPECT_GT(report.fail_red, 200) << "fail cell not rendered red";
  EXPECT_GT(report.banner_red, 1000) << "FAILED banner not rendered";
  EXPECT_EQ(blank.pass_green + blank.fail_red + blank.banner_red, 0);
}

}  // namespace
}  // namespace hilt::report
