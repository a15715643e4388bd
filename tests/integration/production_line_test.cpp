// What a production test line expects of hilt, run as a user runs it (the hilt executable on the
// in-process simulated rig, a real SQLite file): marginal results (docs/procedures.md, "Marginal
// results") and JUnit XML validated by xmllint against tests/data/junit.xsd (docs/reports.md).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/support/child_process.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;
using Result = hilt::testing::ProgramResult;

// A short procedure on the simulated unit: its dt_ge (3.5e-4 s) is inside the 2 ms limit and
// outside a marginal band of 0.1 ms when `marginal` is set.
std::string short_procedure(bool marginal) {
  return std::string(R"(procedure: line-check
version: "1"
steps:
  - attitude: {enu: true, settle_s: 1}
  - nav_reset: {settle_s: 2}
  - scheme: {name: scheme, inner_rates_dps: [6, 12], cycles: 1, rest_s: 2}
  - estimate:
      name: estimate
      limits:
        - {measurement: frame_loss_pct, high: 0.1}
)") + (marginal ? "        - {measurement: dt_ge_s, max_abs: 2.0e-3, marginal_max_abs: 1.0e-4}\n"
                : "        - {measurement: dt_ge_s, max_abs: 2.0e-3}\n");
}

class ProductionLine : public ::testing::Test {
 protected:
  Result hilt(const std::string& args) {
    return hilt::testing::run_program(
        {"/bin/sh", "-c",
         "'" + std::string(HILT_EXE) + "' " + args + " --db '" + db_.string() + "'"});
  }
  std::string write(const std::string& name, const std::string& text) {
    const std::filesystem::path path = dir_.file(name);
    std::ofstream(path) << text;
    return "'" + path.string() + "'";
  }
  static json parse(const Result& r) {
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return json::parse(r.out);
  }

  hilt::testing::TempDir dir_{"hilt-line"};
  std::filesystem::path db_ = dir_.file("hilt.db");
};

TEST_F(ProductionLine, AUnitInsideTheMarginalBandPassesMarkedMarginalEverywhere) {
  const Result run = hilt("run " + write("marginal.yaml", short_procedure(true)));
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  EXPECT_THAT(run.out, HasSubstr("\nPASS (marginal)\nmarginal: estimate: dt_ge_s\n"));
  EXPECT_THAT(run.out, HasSubstr("|x| <= 0.002, marginal |x| <= 1e-04  marginal"));
  const Result clean = hilt("run " + write("clean.yaml", short_procedure(false)));
  ASSERT_EQ(clean.exit_code, 0) << clean.out;
  EXPECT_THAT(clean.out, HasSubstr("\nPASS\n"));

  const json shown = parse(hilt("show 1 --json"));
  EXPECT_EQ(shown["status"], "passed");
  EXPECT_EQ(shown["marginal"], true);
  EXPECT_EQ(shown["verdicts"]["marginal"], 1);
  json dt_ge;
  for (const json& step : shown["steps"])
    for (const json& m : step["measurements"])
      if (m["name"] == "dt_ge_s") dt_ge = m;
  ASSERT_FALSE(dt_ge.is_null());
  EXPECT_EQ(dt_ge["verdict"], "marginal");
  EXPECT_NEAR(dt_ge["value"].get<double>(), 3.5e-4, 2e-6);
  EXPECT_EQ(dt_ge["marginal_low"], -1e-4);
  EXPECT_EQ(dt_ge["marginal_high"], 1e-4);
  EXPECT_EQ(parse(hilt("show 2 --json"))["marginal"], false);
  const Result text = hilt("show 1");
  EXPECT_THAT(text.out, HasSubstr("run 1: passed (marginal)"));
  EXPECT_THAT(text.out, HasSubstr("pass 4, marginal 1, fail 0, info 16"));

  // history --marginal: the marginal run only; both runs passed.
  const json marginal = parse(hilt("history --marginal --json"));
  ASSERT_EQ(marginal.size(), 1u);
  EXPECT_EQ(marginal[0]["id"], 1);
  EXPECT_EQ(parse(hilt("history --status passed --json")).size(), 2u);
  EXPECT_THAT(hilt("history").out, HasSubstr("PASS FAIL INFO MARG"));

  // The exports carry the verdict and the band.
  const Result csv = hilt("export --csv");
  EXPECT_THAT(csv.out, HasSubstr(",verdict,marginal_low,marginal_high,batch,socket\n"));
  EXPECT_THAT(csv.out, HasSubstr(",marginal,-1e-04,1e-04,,\n"));
  int marginal_rows = 0;
  for (const json& row : parse(hilt("export --json")))
    marginal_rows += row["verdict"] == "marginal";
  EXPECT_EQ(marginal_rows, 1);

  // The run's report says so beside its PASSED banner.
  std::ifstream in(dir_.path() / "hilt-runs" / "run-1" / "run-1-report.html");
  const std::string html((std::istreambuf_iterator<char>(in)), {});
  EXPECT_THAT(html, HasSubstr("<span class=\"banner marginal\">MARGINAL</span>"));
  EXPECT_THAT(html, HasSubstr("marginal: dt_ge_s (estimate)"));
  EXPECT_THAT(html, HasSubstr("<td class=\"marginal\">MARGINAL</td>"));
}

// xmllint's answer to an XPath expression over `file`.
std::string xpath(const std::filesystem::path& file, const std::string& expression) {
  std::string out =
      hilt::testing::run_program({"xmllint", "--xpath", expression, file.string()}).out;
  if (!out.empty() && out.back() == '\n') out.pop_back();
  return out;
}

Result validate(const std::filesystem::path& file) {
  return hilt::testing::run_program({"xmllint", "--noout", "--schema",
                                     std::string(HILT_SOURCE_DIR) + "/tests/data/junit.xsd",
                                     file.string()});
}

TEST_F(ProductionLine, JunitOfAGoodAndAFailingUnitValidatesAndCountsAsHiltShowDoes) {
  if (!hilt::testing::program_on_path("xmllint")) GTEST_SKIP() << "xmllint is not installed";
  const std::string procedure = write("p.yaml", short_procedure(false));
  const std::filesystem::path good = dir_.file("good.xml"), bad = dir_.file("bad.xml");
  const Result pass = hilt("run " + procedure + " --junit '" + good.string() + "'");
  ASSERT_EQ(pass.exit_code, 0) << pass.out << pass.err;
  // A unit whose gyro-encoder delay is beyond the 2 ms limit.
  const Result fail =
      hilt("run " + procedure + " --sim-encoder-delay 3e-3 --unit SN-BAD --junit '" + bad.string() +
           "'");
  ASSERT_EQ(fail.exit_code, 1) << fail.out << fail.err;
  for (const auto& [run, file] : {std::pair{1, good}, std::pair{2, bad}}) {
    SCOPED_TRACE(file.string());
    const Result valid = validate(file);
    ASSERT_EQ(valid.exit_code, 0) << valid.err;
    const json shown = parse(hilt("show " + std::to_string(run) + " --json"));
    int measurements = 0, failures = 0;
    for (const json& step : shown["steps"])
      for (const json& m : step["measurements"]) {
        ++measurements;
        failures += m["verdict"] == "fail";
      }
    EXPECT_GT(measurements, 10);
    EXPECT_EQ(xpath(file, "count(//testcase)"), std::to_string(measurements));
    EXPECT_EQ(xpath(file, "count(//failure)"), std::to_string(failures));
    EXPECT_EQ(xpath(file, "string(//testsuite/@failures)"), std::to_string(failures));
    EXPECT_EQ(xpath(file, "string(//property[@name='procedure_sha256']/@value)"),
              shown["procedure_sha256"].get<std::string>());
    EXPECT_EQ(xpath(file, "string(//property[@name='unit_serial']/@value)"),
              shown["unit"].get<std::string>());
    EXPECT_EQ(xpath(file, "string(//property[@name='git_hash']/@value)"),
              shown["git_hash"].get<std::string>());
  }
  EXPECT_EQ(xpath(good, "count(//failure)"), "0");
  EXPECT_EQ(xpath(bad, "count(//failure)"), "1");
  EXPECT_EQ(xpath(bad, "string(//testsuite/@name)"), "line-check 1 / SN-BAD");
  EXPECT_THAT(
      xpath(bad, "string(//testcase[@name='dt_ge_s'][@classname='estimate']/failure/@message)"),
      ::testing::MatchesRegex("dt_ge_s = 0\\.00[0-9]+ s, limit \\|x\\| <= 0\\.002 \\(s\\)"));

  // hilt export --junit: the runs given, or all of them, one suite each.
  const Result both = hilt("export --junit");
  ASSERT_EQ(both.exit_code, 0) << both.err;
  std::ofstream(dir_.file("all.xml")) << both.out;
  ASSERT_EQ(validate(dir_.file("all.xml")).exit_code, 0);
  EXPECT_EQ(xpath(dir_.file("all.xml"), "count(//testsuite)"), "2");
  EXPECT_EQ(xpath(dir_.file("all.xml"), "string(//testsuites/@failures)"), "1");
  const Result one = hilt("export --junit 2");
  std::ofstream(dir_.file("one.xml")) << one.out;
  EXPECT_EQ(xpath(dir_.file("one.xml"), "count(//testsuite)"), "1");
  EXPECT_EQ(xpath(dir_.file("one.xml"), "string(//property[@name='run_id']/@value)"), "2");
  EXPECT_EQ(hilt("export --junit 9").exit_code, 2);
  // A --junit file that cannot be written stops the run before anything is recorded.
  const Result unwritable = hilt("run " + procedure + " --junit /nonexistent-dir/r.xml");
  EXPECT_EQ(unwritable.exit_code, 2);
  EXPECT_THAT(unwritable.err, HasSubstr("--junit /nonexistent-dir/r.xml: cannot write"));
  EXPECT_EQ(parse(hilt("history --json")).size(), 2u);
}

// 30 units, each its own seed; the gyro-encoder delay steps up by 5 us from the 21st. With limits
// from the first 20, the Western Electric rules flag the shift at its first point and nothing
// before it.
TEST_F(ProductionLine, TrendRulesFlagAShiftFromItsFirstPointAndNothingBefore) {
  const std::string procedure = write("p.yaml", short_procedure(false));
  for (int i = 1; i <= 30; ++i) {
    const std::string delay = i <= 20 ? "3.50e-4" : "3.55e-4";
    const Result run = hilt("run " + procedure + " --sim-seed " + std::to_string(i) +
                            " --sim-encoder-delay " + delay);
    ASSERT_EQ(run.exit_code, 0) << i << run.out << run.err;
  }
  const json trend = parse(hilt("trend dt_ge_s --baseline 20 --rules we --capability --json"));
  ASSERT_EQ(trend["n"], 30);
  EXPECT_EQ(trend["baseline"]["n"], 20);
  EXPECT_EQ(trend["rules"], "we");
  ASSERT_FALSE(trend["violations"].empty());
  int first_signal = 1000, first_point = 1000;
  bool we1_at_21 = false;
  for (const json& v : trend["violations"]) {
    first_signal = std::min(first_signal, v["signal_point"].get<int>());
    for (const json& p : v["points"]) first_point = std::min(first_point, p.get<int>());
    we1_at_21 = we1_at_21 || (v["rule"] == "WE1" && v["signal_point"] == 21);
  }
  EXPECT_EQ(first_signal, 21) << trend["violations"].dump();
  EXPECT_EQ(first_point, 21) << trend["violations"].dump();
  EXPECT_TRUE(we1_at_21) << trend["violations"].dump();
  for (int i = 0; i < 20; ++i) EXPECT_TRUE(trend["points"][i]["rules"].empty()) << i;
  for (int i = 20; i < 30; ++i)
    EXPECT_THAT(trend["points"][i]["rules"], ::testing::Contains("WE1")) << i;
  // The baseline's sigma is the estimator's scatter, far below the 5 us step.
  EXPECT_LT(trend["sigma"].get<double>(), 1e-6);
  // Capability of the baseline against the +-2 ms limit, from the points it lists.
  std::vector<double> x;
  for (int i = 0; i < 20; ++i) x.push_back(trend["points"][i]["value"].get<double>());
  double mean = 0, mr = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mean += x[i] / 20;
    if (i) mr += std::fabs(x[i] - x[i - 1]);
  }
  const double within = mr / 19 / 1.128;
  const json& c = trend["capability"];
  EXPECT_EQ(c["n"], 20);
  EXPECT_EQ(c["sigma_within_method"], "average moving range / 1.128");
  EXPECT_NEAR(c["cp"].get<double>(), 4e-3 / (6 * within), 1e-9 * c["cp"].get<double>());
  EXPECT_NEAR(c["cpk"].get<double>(), (2e-3 - mean) / (3 * within), 1e-9 * c["cpk"].get<double>());

  const Result text = hilt("trend dt_ge_s --baseline 20 --rules we --capability --svg '" +
                           dir_.file("t.svg").string() + "'");
  EXPECT_THAT(text.out, HasSubstr("baseline: points 1-20 (20 of 30)"));
  EXPECT_THAT(text.out, HasSubstr("WE1  one point beyond 3 sigma: first at point 21 (run 21"));
  EXPECT_THAT(text.out, HasSubstr("points 21-30 (runs 21 22 23 24 25 26 27 28 29 30)"));
  EXPECT_THAT(text.out, HasSubstr("capability over the baseline's 20 points"));
  std::ifstream svg(dir_.file("t.svg"));
  EXPECT_THAT(std::string((std::istreambuf_iterator<char>(svg)), {}), HasSubstr("WE1 at point 21"));
  EXPECT_EQ(hilt("trend dt_ge_s --rules bogus").exit_code, 2);
  EXPECT_EQ(hilt("trend dt_ge_s --baseline-since 2999-01-01").exit_code, 2);
}

TEST_F(ProductionLine, AMarginalBandOutsideThePassBandIsRefusedBeforeAnythingRuns) {
  const Result bad = hilt("run " + write("bad.yaml", R"(procedure: t
version: "1"
steps:
  - scheme: {}
  - estimate:
      limits:
        - {measurement: dt_ge_s, max_abs: 1.0e-5, marginal_high: 2.0e-5}
)"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("bad.yaml:7:11: steps[1] (estimate).limits[0]: the marginal band "
                                 "must lie inside the pass band (marginal high 2e-05 is above "
                                 "high 1e-05)"));
  EXPECT_FALSE(std::filesystem::exists(db_));
}

}  // namespace
}  // namespace hilt
