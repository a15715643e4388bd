#include "harness/report/report.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/sha256.hpp"
#include "estimation/analysis.hpp"
#include "harness/report/report_text.hpp"
#include "report_test_support.hpp"
#include "tests/support/text.hpp"

namespace hilt::report {
namespace {

using hilt::testing::occurrences;

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using namespace test_support;

constexpr double kDisplayDtGeTolUs = 0.05;  // display fits of a noise-free synthetic capture
constexpr double kNoteTolUs = 0.006;     // the estimator's figure, rounded to 0.01 µs in the note
constexpr double kStairTolMdeg = 0.002;  // per-rate stairs of a noise-free synthetic capture

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A fresh directory per test under the build tree (kept for inspection after the run).
fs::path test_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::path(HILT_BINARY_DIR) / "test-output" / "report_test" / info->name();
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

db::Artifact capture_artifact(std::string kind, const fs::path& path) {
  return {std::move(kind), path.string(), static_cast<std::int64_t>(fs::file_size(path)),
          sha256_file_hex(path)};
}

// A finished acceptance-like run: estimate step (pass), verify step (one fail), two captures.
struct Fixture {
  fs::path dir;
  db::ResultsStore store;
  db::RunId run = 0;
};

Fixture make_run(const fs::path& dir, bool with_captures = true) {
  Fixture f{dir, db::ResultsStore::open(dir / "hilt.db"), 0};
  const db::UnitId unit = f.store.upsert_unit({"SN-0042", "RINS-2A"});
  const db::StationId station =
      f.store.upsert_station({"sim-default", "in-process simulated rig", std::string(64, '1')});
  const db::ProcedureId procedure =
      f.store.upsert_procedure({"acceptance", "1.0", std::string(64, '2'), "name: acceptance\n"});
  f.run = f.store.begin_run({unit, station, procedure, "Ada O'Neil", "0.1.0", "feedc0ffee12", ""});
  const db::StepId estimate = f.store.begin_step(f.run, 3, "estimate");
  f.store.add_measurement(f.run, estimate,
                          {"dt_ge", 3.5e-4, "s", -2e-3, 2e-3, {}, 1e-7, {}, {}, Verdict::kPass});
  f.store.add_measurement(f.run, estimate,
                          {"linear", 1, "", {}, {}, true, {}, {}, {}, Verdict::kPass});
  f.store.finish_step(estimate, StepStatus::kPassed, "");
  const db::StepId verify = f.store.begin_step(f.run, 5, "verify");
  f.store.add_measurement(
      f.run, verify, {"dt_ge_after", 2.2e-5, "s", -1e-5, 1e-5, {}, 1e-7, {}, {}, Verdict::kFail});
  f.store.finish_step(verify, StepStatus::kFailed, "residual dt_ge above 10 µs");
  if (with_captures) {
    SyntheticScheme before;
    write_synthetic_capture(dir / "capture.rins", before);
    f.store.add_artifact(f.run, capture_artifact("capture", dir / "capture.rins"));
    SyntheticScheme after;
    after.dt_ge_s = 2.2e-5;
    after.dt_ga_s = 4e-6;
    write_synthetic_capture(dir / "verify.rins", after);
    f.store.add_artifact(f.run, capture_artifact("capture-verify", dir / "verify.rins"));
  }
  f.store.finish_run(f.run, RunStatus::kFailed, "limit dt_ge_after failed");
  return f;
}

TEST(WriteRunReport, WritesEveryBlockAndRecordsItself) {
  Fixture f = make_run(test_dir());
  const fs::path path = write_run_report(f.store, f.run, f.dir / "out");
  EXPECT_EQ(path, fs::absolute(f.dir / "out" / report_file_name(f.run)).lexically_normal());
  ASSERT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path.string() + ".tmp"));
  const std::string html = read_file(path);

  EXPECT_THAT(html, HasSubstr("banner failed"));
  EXPECT_THAT(html, HasSubstr("limit dt_ge_after failed"));
  for (const std::string& field :
       {std::string("SN-0042"), std::string("RINS-2A"), std::string("sim-default"),
        std::string(64, '1'), std::string(64, '2'), std::string("feedc0ffee12"),
        std::string("Ada O&#39;Neil"), std::string("acceptance v1.0"),
        sha256_file_hex(f.dir / "capture.rins")}) {
    EXPECT_THAT(html, HasSubstr(field)) << field;
  }
  EXPECT_EQ(occurrences(html, "<td class=\"pass\">PASS</td>"), 2u);
  EXPECT_EQ(occurrences(html, "<td class=\"fail\">FAIL</td>"), 1u);
  EXPECT_THAT(html, HasSubstr("residual dt_ge above 10 µs"));
  // Per capture: a turn-round plot at 6 and at 12 °/s, the stair plot, four flips.
  EXPECT_EQ(occurrences(html, "<svg"), 2u * (2 + 1 + 4));
  EXPECT_THAT(html, HasSubstr("before compensation"));
  EXPECT_THAT(html, HasSubstr("after compensation (verification)"));
  // The stair line is the estimation library's dt_ge of each capture (its note, 2 decimals in µs).
  const std::size_t first = html.find("dt_ge = ");
  ASSERT_NE(first, std::string::npos);
  const std::size_t second = html.find("dt_ge = ", first + 1);
  ASSERT_NE(second, std::string::npos);
  const estimation::AnalysisResult before = estimation::analyze_capture(f.dir / "capture.rins");
  const estimation::AnalysisResult after = estimation::analyze_capture(f.dir / "verify.rins");
  ASSERT_TRUE(before.gyro_encoder && after.gyro_encoder);
  EXPECT_NEAR(std::stod(html.substr(first + 8, 12)), before.gyro_encoder->delay_s * 1e6,
              kNoteTolUs);
  EXPECT_NEAR(std::stod(html.substr(second + 8, 12)), after.gyro_encoder->delay_s * 1e6,
              kNoteTolUs);
  EXPECT_THAT(html, HasSubstr("estimation library: dt_ge"));
  EXPECT_THAT(html, HasSubstr("estimation library&#39;s fitted heading"));
  EXPECT_THAT(html, HasSubstr("estimation library&#39;s fitted velocity"));
  // The per-rate stairs (the estimator's) are the synthetic truth 2·ω·dt_ge.
  for (const auto& [label, truth_mdeg] :
       {std::pair{"6.00 °/s: stair ", 4.2}, {"12.00 °/s: stair ", 8.4}}) {
    const std::size_t at = html.find(label);
    ASSERT_NE(at, std::string::npos) << label;
    EXPECT_NEAR(std::stod(html.substr(at + std::string(label).size(), 10)), truth_mdeg,
                kStairTolMdeg)
        << label;
  }
  EXPECT_THAT(html, Not(HasSubstr("Warnings")));

  const db::RunRecord record = f.store.run(f.run);
  ASSERT_EQ(record.artifacts.size(), 3u);
  const db::Artifact& report = record.artifacts.back().artifact;
  EXPECT_EQ(report.kind, "report");
  EXPECT_EQ(report.path, path.string());
  EXPECT_EQ(report.size_bytes, static_cast<std::int64_t>(fs::file_size(path)));
  EXPECT_EQ(report.sha256, sha256_file_hex(path));
}

const ReportSection& section(const ReportData& data, const std::string& title) {
  for (const ReportSection& s : data.sections) {
    if (s.title == title) return s;
  }
  ADD_FAILURE() << "no section " << title;
  static const ReportSection none;
  return none;
}

TEST(BuildRunReport, PlotsAreTheEstimatorsResultForTheSameCapture) {
  Fixture f = make_run(test_dir());
  const ReportData data = build_run_report(f.store, f.run);
  const estimation::AnalysisResult truth = estimation::analyze_capture(f.dir / "capture.rins");
  ASSERT_TRUE(truth.gyro_encoder && truth.gyro_accel);
  const estimation::GyroEncoderResult& ge = *truth.gyro_encoder;

  // Stair against rate: the estimator's per-rate stairs, their errors and its line, exactly.
  const ReportSection& stair = section(data, "Stair against rate — before compensation");
  ASSERT_EQ(stair.plots.size(), 1u);
  const PlotSeries& points = stair.plots[0].series.at(0);
  ASSERT_EQ(points.points.size(), ge.rates.size());  // 6 and 12 °/s, both with turn-rounds
  for (std::size_t i = 0; i < ge.rates.size(); ++i) {
    EXPECT_EQ(points.points[i].x, ge.rates[i].rate_dps) << i;
    EXPECT_EQ(points.points[i].y, ge.rates[i].stair_deg * 1e3) << i;
    EXPECT_EQ(points.y_err[i], ge.rates[i].stderr_deg * 1e3) << i;
  }
  const PlotSeries& line = stair.plots[0].series.at(1);
  EXPECT_EQ(line.points[0].y, ge.hysteresis_deg * 1e3);
  EXPECT_NEAR((line.points[1].y - line.points[0].y) / line.points[1].x, 2 * ge.delay_s * 1e3,
              1e-12);

  // Heading: one plot per rate, its stair the estimator's; every turn-round it found is drawn.
  const ReportSection& heading =
      section(data, "Heading around the turn-rounds — before compensation");
  ASSERT_EQ(heading.plots.size(), ge.rates.size());
  std::size_t drawn = 0;
  for (std::size_t i = 0; i < ge.rates.size(); ++i) {
    const std::string expected = "stair " + fixed(ge.rates[i].stair_deg * 1e3, 4) + " ± " +
                                 fixed(ge.rates[i].stderr_deg * 1e3, 4) + " mdeg (" +
                                 std::to_string(ge.rates[i].turnrounds) + " turn-rounds)";
    EXPECT_THAT(heading.plots[i].note, HasSubstr(expected));
    drawn += heading.plots[i].series.size() / 3;  // data, fit before, fit after
  }
  std::size_t turn_rounds = 0;
  for (const estimation::InnerEvent& e : ge.events) turn_rounds += e.kind == "turn_round";
  EXPECT_EQ(drawn, turn_rounds);

  // Flips: one plot per estimated flip, with its step and the dt_ga it gives.
  const ReportSection& flips =
      section(data, "Velocity around the outer flips — before compensation");
  ASSERT_EQ(flips.plots.size(), truth.gyro_accel->flips.size());
  for (std::size_t i = 0; i < flips.plots.size(); ++i) {
    const estimation::FlipEvent& fe = truth.gyro_accel->flips[i];
    EXPECT_THAT(flips.plots[i].note,
                HasSubstr("Δv " + fixed(fe.stair_mps * 1e3, 3) + " mm/s → dt_ga " +
                          fixed(fe.stair_mps / fe.gain_mps_per_s * 1e6, 1) + " µs"));
  }
}

TEST(WriteRunReport, CaptureWithoutAnEstimateIsPlottedRawWithTheReason) {
  const fs::path dir = test_dir();
  Fixture f = make_run(dir, false);
  write_synthetic_capture(dir / "short.rins", unestimable_scheme());
  f.store.add_artifact(f.run, capture_artifact("capture", dir / "short.rins"));
  const std::string html = read_file(write_run_report(f.store, f.run, dir));
  // Raw turn-rounds at 6 and 12 °/s, the empty stair plot, four raw flips.
  EXPECT_EQ(occurrences(html, "<svg"), 2u + 1 + 4);
  EXPECT_EQ(occurrences(html, "(no estimate)</text>"), 2u + 4);  // the plot titles
  EXPECT_THAT(html, HasSubstr("no gyro-encoder result (no inner transition between "
                              "constant-rate plateaus)"));
  EXPECT_THAT(html, HasSubstr("no gyro-accelerometer result (no outer flip with enough data "
                              "before and after it)"));
  EXPECT_THAT(html, HasSubstr("no gyro-encoder estimate"));
  EXPECT_THAT(html, Not(HasSubstr("dt_ge = ")));
  EXPECT_THAT(html, Not(HasSubstr("Warnings")));
}

TEST(WriteRunReport, RecordsTheReportOnceUnlessTheCallerDoes) {
  Fixture f = make_run(test_dir(), false);
  const fs::path path = write_run_report(f.store, f.run, f.dir);
  const std::string first_sha = sha256_file_hex(path);
  write_run_report(f.store, f.run, f.dir);
  const bool same_bytes = sha256_file_hex(path) == first_sha;  // same second: same page
  std::size_t reports = 0;
  for (const auto& a : f.store.run(f.run).artifacts) reports += a.artifact.kind == "report";
  EXPECT_EQ(reports, same_bytes ? 1u : 2u);

  ReportOptions options;
  options.record_artifact = false;
  write_run_report(f.store, f.run, f.dir / "again", options);
  std::size_t after = 0;
  for (const auto& a : f.store.run(f.run).artifacts) after += a.artifact.kind == "report";
  EXPECT_EQ(after, reports);
}

TEST(WriteRunReport, MissingAndChangedCapturesAreWarningsNotErrors) {
  const fs::path dir = test_dir();
  Fixture f = make_run(dir, false);
  f.store.add_artifact(f.run, {"capture", (dir / "gone.rins").string(), 10, std::string(64, 'e')});
  SyntheticScheme scheme;
  scheme.rates_dps = {6.0};
  write_synthetic_capture(dir / "changed.rins", scheme);
  db::Artifact changed = capture_artifact("capture-verify", dir / "changed.rins");
  changed.sha256 = std::string(64, '0');
  f.store.add_artifact(f.run, changed);
  std::ofstream(dir / "garbage.rins") << "not a capture";
  f.store.add_artifact(f.run, capture_artifact("capture", dir / "garbage.rins"));

  const std::string html = read_file(write_run_report(f.store, f.run, dir));
  EXPECT_THAT(html, HasSubstr("Warnings"));
  EXPECT_THAT(html, HasSubstr("gone.rins not found"));
  EXPECT_THAT(html, HasSubstr("has changed since it was recorded"));
  EXPECT_THAT(html, HasSubstr("garbage.rins holds no NAV frames"));
  EXPECT_THAT(html, HasSubstr("after compensation (verification)"));  // still plotted

  ReportOptions trusting;
  trusting.verify_capture_hashes = false;
  const ReportData unchecked = build_run_report(f.store, f.run, trusting);
  EXPECT_THAT(unchecked.warnings, Not(::testing::Contains(HasSubstr("has changed"))));
}

// A run hands its own analyses to its report, which then reads no capture again: a kept analysis
// is used for its file, unless the file's sha256 is no longer the recorded one (then the file is
// read: the report plots what it holds). The files here no longer hold frames after their analysis.
TEST(WriteRunReport, TakesTheRunsOwnAnalysisOfAnUnchangedCapture) {
  const fs::path dir = test_dir();
  Fixture f = make_run(dir, false);
  estimation::AnalysedCaptures analysed;
  auto analyse_then_empty = [&](const fs::path& file) {
    write_synthetic_capture(file, {});
    f.store.add_artifact(f.run, capture_artifact("capture", file));
    analysed.keep(file, estimation::analyze_series_in_full(estimation::load_series(file)));
    std::ofstream(file, std::ios::trunc) << "not a capture";
  };
  analyse_then_empty(dir / "kept.rins");

  ReportOptions trusting;  // the recorded hash is the former file's: not checked here
  trusting.verify_capture_hashes = false;
  trusting.analysed = &analysed;
  const ReportData kept = build_run_report(f.store, f.run, trusting);
  EXPECT_THAT(kept.warnings, Not(::testing::Contains(HasSubstr("holds no NAV frames"))));
  EXPECT_FALSE(analysed.take(dir / "kept.rins").has_value());  // taken by the report

  analyse_then_empty(dir / "changed.rins");
  ReportOptions checking;
  checking.analysed = &analysed;
  const ReportData changed = build_run_report(f.store, f.run, checking);
  EXPECT_THAT(changed.warnings, ::testing::Contains(HasSubstr("changed.rins has changed")));
  EXPECT_THAT(changed.warnings, ::testing::Contains(HasSubstr("changed.rins holds no NAV frames")));
}

TEST(WriteRunReport, RelativeCapturePathsResolveBesideTheDatabase) {
  const fs::path dir = test_dir();
  Fixture f = make_run(dir, false);
  write_synthetic_capture(dir / "relative.rins", {});
  db::Artifact a = capture_artifact("capture", dir / "relative.rins");
  a.path = "relative.rins";  // not under the current directory of the test
  f.store.add_artifact(f.run, a);
  const std::string html = read_file(write_run_report(f.store, f.run, dir / "out"));
  EXPECT_THAT(html, Not(HasSubstr("not found")));
  EXPECT_THAT(html, HasSubstr("Turn-rounds at 12.0 °/s"));
  EXPECT_EQ(default_report_dir(f.store, f.run), dir);
}

TEST(WriteRunReport, UnknownRunThrowsAndWritesNothing) {
  const fs::path dir = test_dir();
  Fixture f = make_run(dir, false);
  EXPECT_THROW(write_run_report(f.store, f.run + 100, dir / "out"), db::RunNotFound);
  EXPECT_FALSE(fs::exists(dir / "out" / report_file_name(f.run + 100)));
}

TEST(WriteRunReport, RunningRunIsReportedWithAWarning) {
  const fs::path dir = test_dir();
  db::ResultsStore store = db::ResultsStore::open(dir / "hilt.db");
  const db::RunId run =
      store.begin_run({store.upsert_unit({"SN-1", ""}), store.upsert_station({"s", "", ""}),
                       store.upsert_procedure({"p", "1", "", ""}), "", "", "", ""});
  const ReportData data = build_run_report(store, run);
  EXPECT_EQ(data.trace.status, "running");
  EXPECT_THAT(data.warnings, ::testing::Contains(HasSubstr("still running")));
  EXPECT_THAT(data.warnings, ::testing::Contains(HasSubstr("no plots")));
}

TEST(WriteRunReport, ChromiumScreenshotOfARealRunIsNotBlank) {
  if (!chromium_available()) {
    GTEST_SKIP() << "/usr/bin/chromium not installed (scripts/dev set-up installs it): "
                    "screenshot check skipped";
  }
  Fixture f = make_run(test_dir());
  const fs::path html = write_run_report(f.store, f.run, f.dir);
  const fs::path png = f.dir / "report.png";
  ASSERT_TRUE(screenshot(html, png, f.dir / "profile"))
      << "chromium failed; see " << f.dir / "profile" / "chromium.log";
  const PixelCounts c = count_pixels(png);
  ASSERT_EQ(c.width, 1200);
  ASSERT_EQ(c.height, 3000);
  EXPECT_GT(static_cast<double>(c.non_white) / (1200.0 * 3000.0), 0.02) << c.non_white;
  EXPECT_GT(c.banner_red, 1000) << "FAILED banner not rendered";
  EXPECT_GT(c.pass_green, 2 * 200) << "pass cells not rendered green";
  EXPECT_GT(c.fail_red, 200) << "fail cell not rendered red";
}

}  // namespace
}  // namespace hilt::report
