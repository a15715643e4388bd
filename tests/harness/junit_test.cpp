// JUnit XML from recorded runs: every step status and verdict maps to its element, the counts add
// up, the text is escaped, and the document validates against the common JUnit schema
// (tests/data/junit.xsd) with xmllint (libxml2).
#include "harness/report/junit.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "tests/support/child_process.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt::report {
namespace {

using ::testing::HasSubstr;

db::StepRecord step(int index, std::string name, StepStatus status, std::string message = "") {
  db::StepRecord s;
  s.index = index;
  s.name = std::move(name);
  s.status = status;
  s.message = std::move(message);
  s.start_utc = "2026-12-01T08:00:00.000Z";
  s.end_utc = "2026-12-01T08:00:02.500Z";
  return s;
}

void measure(db::StepRecord& s, hilt::Measurement m) {
  db::MeasurementRecord r;
  r.id = static_cast<db::MeasurementId>(s.measurements.size() + 1);
  r.measurement = std::move(m);
  s.measurements.push_back(std::move(r));
}

// A run with one of each: a passed, a marginal, a failed and a data measurement, a compensation
// that failed without a measurement, an aborted step and a skipped one.
db::RunRecord every_case() {
  db::RunRecord run;
  run.summary.id = 4;
  run.summary.status = RunStatus::kAborted;
  run.summary.reason = "step 3 (verify): unit link lost";
  run.summary.unit_serial = "SN-<&\"1\">";
  run.summary.unit_model = "RINS-2A";
  run.summary.station_name = "lab-1";
  run.summary.procedure_name = "acceptance";
  run.summary.procedure_version = "1.1";
  run.summary.operator_name = "ann";
  run.summary.start_utc = "2026-12-01T08:00:00.000Z";
  run.summary.end_utc = "2026-12-01T08:10:30.250Z";
  run.uuid = "01890000-0000-7000-8000-000000000004";
  run.software_version = "0.9.0";
  run.git_hash = "abc123";
  run.host = "lab-pc";
  run.station_config_sha256 = std::string(64, 'c');
  run.procedure_sha256 = std::string(64, 'd');
  db::StepRecord estimate = step(0, "estimate asynchronies", StepStatus::kFailed);
  measure(estimate, {.name = "dt_ge_s",
                     .value = 3e-3,
                     .unit = "s",
                     .low = -2e-3,
                     .high = 2e-3,
                     .verdict = Verdict::kFail});
  measure(estimate, {.name = "dt_ga_s",
                     .value = 5.2e-4,
                     .unit = "s",
                     .low = -2e-3,
                     .high = 2e-3,
                     .marginal_low = -1e-4,
                     .marginal_high = 1e-4,
                     .verdict = Verdict::kMarginal});
  measure(estimate, {.name = "linear", .value = 1, .expected = true, .verdict = Verdict::kPass});
  measure(estimate, {.name = "rates", .value = 3});
  run.steps.push_back(estimate);
  run.steps.push_back(step(1, "compensate", StepStatus::kFailed, "estimate beyond +-10 ms"));
  run.steps.push_back(step(2, "verify", StepStatus::kAborted, "unit link lost\x01"));
  run.steps.push_back(step(3, "back to ENU", StepStatus::kSkipped));
  return run;
}

// xmllint's answer to an XPath expression over `file`.
std::string xpath(const std::filesystem::path& file, const std::string& expression) {
  std::string out =
      hilt::testing::run_program({"xmllint", "--xpath", expression, file.string()}).out;
  if (!out.empty() && out.back() == '\n') out.pop_back();
  return out;
}

class Junit : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!hilt::testing::program_on_path("xmllint")) GTEST_SKIP() << "xmllint is not installed";
  }
  std::filesystem::path write(const std::vector<db::RunRecord>& runs) {
    std::ofstream out(file_);
    write_junit(out, runs);
    return file_;
  }
  hilt::testing::ProgramResult validate() {
    return hilt::testing::run_program({"xmllint", "--noout", "--schema",
                                       std::string(HILT_SOURCE_DIR) + "/tests/data/junit.xsd",
                                       file_.string()});
  }
  hilt::testing::TempDir dir_{"hilt-junit"};
  std::filesystem::path file_ = dir_.file("r.xml");
};

TEST_F(Junit, EveryStatusAndVerdictHasItsElementAndTheDocumentValidates) {
  const auto file = write({every_case()});
  const hilt::testing::ProgramResult valid = validate();
  ASSERT_EQ(valid.exit_code, 0) << valid.err;
  // 4 measurements + the failed compensation + the aborted and the skipped step.
  EXPECT_EQ(xpath(file, "count(//testcase)"), "7");
  EXPECT_EQ(xpath(file, "string(//testsuite/@tests)"), "7");
  EXPECT_EQ(xpath(file, "count(//failure)"), "2");
  EXPECT_EQ(xpath(file, "string(//testsuite/@failures)"), "2");
  EXPECT_EQ(xpath(file, "count(//error)"), "1");
  EXPECT_EQ(xpath(file, "string(//testsuite/@errors)"), "1");
  EXPECT_EQ(xpath(file, "count(//skipped)"), "1");
  EXPECT_EQ(xpath(file, "string(//testsuite/@skipped)"), "1");
  EXPECT_EQ(xpath(file, "string(//testsuites/@tests)"), "7");
  EXPECT_EQ(xpath(file, "string(//testsuite/@name)"), "acceptance 1.1 / SN-<&\"1\">");
  EXPECT_EQ(xpath(file, "string(//testsuite/@time)"), "630.250");
  EXPECT_EQ(xpath(file, "string(//testsuite/@timestamp)"), "2026-12-01T08:00:00");
  EXPECT_EQ(xpath(file, "string(//testcase[@name='dt_ge_s']/@classname)"), "estimate asynchronies");
  EXPECT_EQ(xpath(file, "string(//testcase[@name='dt_ge_s']/failure/@message)"),
            "dt_ge_s = 0.003 s, limit |x| <= 0.002 (s)");
  EXPECT_EQ(xpath(file, "string(//testcase[@name='dt_ga_s']/system-out)"),
            "marginal: dt_ga_s = 0.00052 s, limit |x| <= 0.002, marginal |x| <= 1e-04 (s)");
  EXPECT_EQ(xpath(file, "string(//testcase[@name='compensate']/failure/@message)"),
            "failed: estimate beyond +-10 ms");
  EXPECT_EQ(xpath(file, "string(//testcase[@name='verify']/error/@message)"),
            "aborted: unit link lost\\x01");
  EXPECT_EQ(xpath(file, "string(//testcase[@name='verify']/@time)"), "2.500");
  EXPECT_EQ(xpath(file, "string(//testcase[@name='back to ENU']/skipped/@message)"), "skipped");
  for (const auto& [name, value] :
       std::vector<std::pair<std::string, std::string>>{{"unit_serial", "SN-<&\"1\">"},
                                                        {"station", "lab-1"},
                                                        {"procedure_version", "1.1"},
                                                        {"procedure_sha256", std::string(64, 'd')},
                                                        {"software_version", "0.9.0"},
                                                        {"git_hash", "abc123"},
                                                        {"run_status", "aborted"}})
    EXPECT_EQ(xpath(file, "string(//property[@name='" + name + "']/@value)"), value) << name;
}

TEST_F(Junit, ARetriedStepSaysWhyInItsAttemptsTestcase) {
  db::RunRecord run = every_case();
  run.steps.resize(1);
  run.steps[0] = step(0, "scheme", StepStatus::kDone,
                      "attempt 1 retried (unit_link_lost): unit link lost: no NAV frame for 2 s");
  measure(run.steps[0], {.name = "attempts", .value = 2});
  write({run});
  ASSERT_EQ(validate().exit_code, 0);
  EXPECT_EQ(xpath(file_, "count(//testcase)"), "1");
  EXPECT_EQ(xpath(file_, "count(//failure)"), "0");
  EXPECT_EQ(
      xpath(file_, "string(//testcase[@name='attempts']/system-out)"),
      "attempts = 2: attempt 1 retried (unit_link_lost): unit link lost: no NAV frame for 2 s");
}

TEST_F(Junit, OneSuitePerRunAndAnEmptyListIsAnEmptyDocument) {
  db::RunRecord second = every_case();
  second.summary.id = 5;
  second.steps.resize(1);
  write({every_case(), second});
  ASSERT_EQ(validate().exit_code, 0);
  EXPECT_EQ(xpath(file_, "count(//testsuite)"), "2");
  EXPECT_EQ(xpath(file_, "string(//testsuites/@tests)"), "11");
  EXPECT_EQ(xpath(file_, "string(//testsuites/@failures)"), "3");
  write({});
  ASSERT_EQ(validate().exit_code, 0);
  EXPECT_EQ(xpath(file_, "count(//testsuite)"), "0");
}

TEST_F(Junit, TheSchemaRejectsWhatCiServersWouldNot) {
  // The check can fail: a testcase without a name, a suite without its tests count.
  std::ofstream(file_) << "<?xml version=\"1.0\"?><testsuites><testsuite name=\"x\">"
                          "<testcase classname=\"y\"/></testsuite></testsuites>\n";
  const hilt::testing::ProgramResult invalid = validate();
  EXPECT_NE(invalid.exit_code, 0);
  EXPECT_THAT(invalid.err, HasSubstr("'tests' is required"));
  EXPECT_THAT(invalid.err, HasSubstr("'name' is required"));
}

}  // namespace
}  // namespace hilt::report
