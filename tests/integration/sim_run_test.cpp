// hilt run end to end on the in-process simulated rig: the real world (sim), the real estimators,
// a real SQLite file. The acceptance cases of docs/procedures.md on the CI-sized procedure (the
// full acceptance procedure runs in the benchmark and in hilt_run_process_test).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "db/results_store.hpp"
#include "harness/cli/terminal/progress_display.hpp"
#include "harness/cli/terminal/run_output.hpp"
#include "harness/run/run_job.hpp"
#include "procedures/loader.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt::run {
namespace {

using ::testing::HasSubstr;

constexpr double kGeTolS = 2e-6;  // CI-sized procedure: one cycle per rate
constexpr double kGaTolS = 30e-6;

class SimRunTest : public ::testing::Test {
 protected:
  void SetUp() override {
    request_.procedure = "ci-acceptance";
    request_.db_path = dir_ / "hilt.db";
  }

  // As `hilt run` renders it (the verdict table in out_), with its exit code.
  RunOutcome run() {
    out_.str("");
    terminal::ProgressDisplay terminal(log_.get(), out_, false);
    RunOutcome outcome = run_job(request_, terminal);
    exit_code_ = terminal::exit_code_for(outcome.result.status);
    return outcome;
  }
  // The recorded measurement `name` of the first step whose name starts with `step`.
  hilt::Measurement measurement(db::RunId run, const std::string& step, const std::string& name) {
    db::ResultsStore store = db::ResultsStore::open(dir_ / "hilt.db");
    const db::RunRecord record = store.run(run);
    for (const db::StepRecord& s : record.steps)
      if (s.name.rfind(step, 0) == 0)
        for (const db::MeasurementRecord& m : s.measurements)
          if (m.measurement.name == name) return m.measurement;
    ADD_FAILURE() << "no measurement " << name << " in step " << step;
    return {};
  }

  hilt::testing::TempDir tmp_{"hilt-sim-run"};
  const std::filesystem::path dir_ = tmp_.path();
  RunRequest request_;
  std::ostringstream out_;
  int exit_code_ = -1;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> log_{std::tmpfile(), &std::fclose};
};

TEST_F(SimRunTest, DefaultUnitPassesAndEverythingIsRecorded) {
  const RunOutcome o = run();
  EXPECT_EQ(exit_code_, 0) << out_.str();
  EXPECT_THAT(out_.str(), HasSubstr("\nPASS\n"));
  const hilt::Measurement ge = measurement(o.run, "estimate", "dt_ge_s");
  EXPECT_NEAR(ge.value, 3.5e-4, kGeTolS);
  EXPECT_EQ(ge.verdict, Verdict::kPass);
  EXPECT_NEAR(measurement(o.run, "estimate", "dt_ga_s").value, 5.2e-4, kGaTolS);
  // After compensation the residuals are tiny.
  EXPECT_LT(std::abs(measurement(o.run, "verify", "dt_ge_s").value), 10e-6);
  EXPECT_EQ(measurement(o.run, "estimate", "frame_loss_pct").value, 0.0);

  db::ResultsStore store = db::ResultsStore::open(dir_ / "hilt.db");
  const db::RunRecord record = store.run(o.run);
  EXPECT_EQ(record.summary.status, RunStatus::kPassed);
  EXPECT_EQ(record.summary.procedure_name, "ci-acceptance");
  EXPECT_EQ(record.procedure_sha256, procedures::resolve_procedure("ci-acceptance").sha256);
  EXPECT_EQ(record.summary.unit_serial, "SIM-1");
  EXPECT_EQ(record.steps.size(), 6u);
  EXPECT_EQ(record.summary.fail_count, 0);
  EXPECT_GT(record.summary.pass_count, 10);
  int captures = 0;
  for (const db::ArtifactRecord& a : record.artifacts) {
    if (a.artifact.kind.rfind("capture", 0) != 0) continue;
    ++captures;
    EXPECT_TRUE(std::filesystem::exists(a.artifact.path));
    EXPECT_EQ(static_cast<std::int64_t>(std::filesystem::file_size(a.artifact.path)),
              a.artifact.size_bytes);
    EXPECT_EQ(a.artifact.sha256.size(), 64u);
  }
  EXPECT_EQ(captures, 2);
}

TEST_F(SimRunTest, EncoderDelayBeyondTheCompensableRangeFails) {
  request_.sim.encoder_delay_s = 3e-3;
  const RunOutcome o = run();
  EXPECT_EQ(exit_code_, 1) << out_.str();
  const hilt::Measurement ge = measurement(o.run, "estimate", "dt_ge_s");
  EXPECT_NEAR(ge.value, 3e-3, 10 * kGeTolS);
  EXPECT_EQ(ge.verdict, Verdict::kFail);
  EXPECT_THAT(out_.str(), HasSubstr("FAIL"));
  EXPECT_THAT(out_.str(), ::testing::ContainsRegex(
                              "dt_ge_s +0\\.00(29[0-9]*|3|30[0-9]*) s +\\|x\\| <= 0\\.002 +FAIL"));
}

TEST_F(SimRunTest, LargeHysteresisFailsTheHysteresisLimit) {
  request_.sim.hysteresis_deg = 1e-3;
  const RunOutcome o = run();
  EXPECT_EQ(exit_code_, 1) << out_.str();
  EXPECT_EQ(measurement(o.run, "estimate", "hysteresis_acceptable").verdict, Verdict::kFail);
  EXPECT_NEAR(measurement(o.run, "estimate", "hysteresis_deg").value, 1e-3, 1e-4);
  // The delay is still measured right: hysteresis is separated from it.
  EXPECT_NEAR(measurement(o.run, "estimate", "dt_ge_s").value, 3.5e-4, 5 * kGeTolS);
}

TEST_F(SimRunTest, SeedChangesTheNoiseNotTheVerdict) {
  request_.sim.seed = 1;
  const RunOutcome a = run();
  request_.sim.seed = 7;
  const RunOutcome b = run();
  EXPECT_EQ(a.result.status, RunStatus::kPassed);
  EXPECT_EQ(b.result.status, RunStatus::kPassed);
  const double ge_a = measurement(a.run, "estimate", "dt_ge_s").value;
  const double ge_b = measurement(b.run, "estimate", "dt_ge_s").value;
  EXPECT_NE(ge_a, ge_b);
  EXPECT_NEAR(ge_a, ge_b, 2 * kGeTolS);
}

TEST_F(SimRunTest, WrongTableZeroInTheStationFailsAtTheAttitudeCheck) {
  request_.sim.table_zero_error_deg = 0.5;
  const RunOutcome o = run();
  EXPECT_EQ(exit_code_, 1);
  EXPECT_NEAR(measurement(o.run, "attitude", "heading_error_deg").value, 0.5, 0.01);
  EXPECT_THAT(out_.str(), HasSubstr("table_zero_azimuth_deg"));
}

// A precision-targeted scheme at 6 and 12 deg/s, then the estimate step.
std::string targeted_procedure(const std::string& targets, int max_cycles) {
  return "procedure: targeted\nversion: \"1\"\nsteps:\n  - nav_reset: {settle_s: 1}\n"
         "  - scheme:\n      name: targeted scheme\n      inner_rates_dps: [6, 12]\n"
         "      target_stderr: " +
         targets + "\n      max_cycles: " + std::to_string(max_cycles) +
         "\n  - estimate:\n      limits:\n        - {measurement: dt_ge_s, max_abs: 2.0e-3}\n";
}

const procedures::StepResult& step_of(const RunOutcome& o, const std::string& type) {
  for (const procedures::StepResult& s : o.result.steps)
    if (s.type == type) return s;
  throw std::runtime_error("no step " + type);
}

TEST_F(SimRunTest, TargetedSchemeStopsAtTheFirstBlockThatMeetsItsTargets) {
  const std::filesystem::path file = dir_ / "targeted.yaml";
  std::ofstream(file) << targeted_procedure("{dt_ge_s: 1.0e-6, dt_ga_s: 10.0e-6}", 3);
  request_.procedure = file.string();
  const RunOutcome o = run();
  EXPECT_EQ(exit_code_, 0) << out_.str();
  const procedures::StepResult& scheme = step_of(o, "scheme");
  EXPECT_EQ(scheme.status, StepStatus::kPassed);
  EXPECT_THAT(scheme.message, HasSubstr("precision targets met after 1 of at most 3 blocks"));
  EXPECT_EQ(measurement(o.run, "targeted", "blocks").value, 1.0);
  const hilt::Measurement ga = measurement(o.run, "targeted", "dt_ga_stderr_s");
  EXPECT_EQ(ga.verdict, Verdict::kPass);
  EXPECT_GT(ga.value, 0.5e-6);
  EXPECT_LT(ga.value, 10e-6);
  // The stopping rule read the estimate of the same data the estimate step analyses.
  const hilt::Measurement ge = measurement(o.run, "targeted", "dt_ge_stderr_s");
  const hilt::Measurement estimated = measurement(o.run, "estimate", "dt_ge_s");
  ASSERT_TRUE(estimated.std_error);
  EXPECT_NEAR(*estimated.std_error / ge.value, 1.0, 0.01);
  EXPECT_NEAR(estimated.value, 3.5e-4, kGeTolS);
}

TEST_F(SimRunTest, TargetedSchemeRunsToMaxCyclesAndRecordsTheTargetNotMet) {
  const std::filesystem::path file = dir_ / "targeted.yaml";
  std::ofstream(file) << targeted_procedure("{dt_ga_s: 0.1e-6}", 2);
  request_.procedure = file.string();
  const RunOutcome o = run();
  EXPECT_EQ(exit_code_, 1) << out_.str();
  const procedures::StepResult& scheme = step_of(o, "scheme");
  EXPECT_EQ(scheme.status, StepStatus::kFailed);
  EXPECT_THAT(scheme.message,
              HasSubstr("precision targets NOT met after 2 of at most 2 blocks: dt_ga_stderr_s"));
  EXPECT_EQ(measurement(o.run, "targeted", "blocks").value, 2.0);
  const hilt::Measurement ga = measurement(o.run, "targeted", "dt_ga_stderr_s");
  EXPECT_EQ(ga.verdict, Verdict::kFail);
  EXPECT_GT(ga.value, 0.1e-6);
  db::ResultsStore store = db::ResultsStore::open(dir_ / "hilt.db");
  EXPECT_EQ(store.run(o.run).summary.status, RunStatus::kFailed);
}

TEST_F(SimRunTest, InvalidProcedureRecordsNothing) {
  const std::filesystem::path bad = dir_ / "bad.yaml";
  std::ofstream(bad) << "procedure: bad\nversion: 1\nsteps:\n  - scheme: {cycles: 500}\n";
  request_.procedure = bad.string();
  try {
    run();
    FAIL() << "no error";
  } catch (const hilt::InputError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("bad.yaml:4:22: steps[0] (scheme).cycles = 500 is outside 1 .. 100"));
  }
  EXPECT_FALSE(std::filesystem::exists(dir_ / "hilt.db"));
}

}  // namespace
}  // namespace hilt::run
