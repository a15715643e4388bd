// The built-in acceptance 1.1 (precision-targeted scheme) against 1.0 (acceptance-1.0,
// 4 cycles) on the in-process simulated rig: the same verdicts for good units, the known failure
// cases still fail on the same measurement, and a unit 10x noisier than the grade runs the
// targeted scheme to max_cycles and records the targets not met.
// Seeds: HILT_ACCURACY_SEEDS (default 2; the check is stated for 20:
// `HILT_ACCURACY_SEEDS=20 ctest --preset default -L accuracy`).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <map>
#include <random>
#include <sstream>

#include "harness/run/run_job.hpp"
#include "procedures/loader.hpp"
#include "procedures/scheme_timing.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt::run {
namespace {

int seeds() {
  const char* env = std::getenv("HILT_ACCURACY_SEEDS");
  const int n = env ? std::atoi(env) : 2;
  return n > 0 ? n : 2;
}

class AcceptanceVersionsTest : public ::testing::Test {
 protected:
  RunOutcome run(const std::string& procedure, const sim::SimOptions& sim) {
    RunRequest request;
    request.procedure = procedure;
    request.db_path = dir_ / "hilt.db";
    request.sim = sim;
    RunEvents quiet;
    return run_job(request, quiet);
  }

  void expect_both_fail(const sim::SimOptions& sim, const std::string& measurement);

  hilt::testing::TempDir tmp_{"hilt-acceptance-versions"};
  const std::filesystem::path dir_ = tmp_.path();
};

// The verdict of every judged measurement, by step type and name.
std::map<std::string, Verdict> verdicts(const RunOutcome& o, const std::string& step_type) {
  std::map<std::string, Verdict> out;
  for (const procedures::StepResult& s : o.result.steps)
    if (s.type == step_type)
      for (const procedures::Judged& j : s.measurements)
        if (j.measurement.verdict != Verdict::kNone)
          out[j.measurement.name] = j.measurement.verdict;
  return out;
}

const procedures::StepResult& scheme_step(const RunOutcome& o) {
  for (const procedures::StepResult& s : o.result.steps)
    if (s.type == "scheme") return s;
  throw std::runtime_error("no scheme step");
}

double recorded(const procedures::StepResult& s, const std::string& name) {
  for (const procedures::Judged& j : s.measurements)
    if (j.measurement.name == name) return j.measurement.value;
  ADD_FAILURE() << "no measurement " << name << " in " << s.name;
  return 0;
}

// Both versions: the same run status and the same verdict of every estimate and verify limit.
void expect_same_verdicts(const RunOutcome& v10, const RunOutcome& v11) {
  EXPECT_EQ(v10.result.status, v11.result.status);
  EXPECT_EQ(v10.result.status, v11.result.status);
  for (const char* type : {"estimate", "verify"}) {
    SCOPED_TRACE(type);
    EXPECT_EQ(verdicts(v10, type), verdicts(v11, type));
  }
}

TEST_F(AcceptanceVersionsTest, GoodUnitsGetTheSameVerdictsInAThirdOfTheRigTime) {
  for (int seed = 1; seed <= seeds(); ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    // A good unit: the ICD grade, delays anywhere within +-1.5 ms (compensable).
    sim::SimOptions sim;
    sim.seed = static_cast<std::uint64_t>(seed);
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed) * 104729 + 7);
    std::uniform_real_distribution<double> delay(-1.5e-3, 1.5e-3);
    sim.encoder_delay_s = delay(rng);
    sim.accel_delay_s = delay(rng);
    const RunOutcome v10 = run("acceptance-1.0", sim);
    const RunOutcome v11 = run("acceptance", sim);
    EXPECT_EQ(v11.result.status, RunStatus::kPassed) << v11.result.reason;
    expect_same_verdicts(v10, v11);
    // The ICD grade meets the targets after the first block: a quarter of 1.0's cycles.
    EXPECT_EQ(recorded(scheme_step(v11), "blocks"), 1.0);
  }
  const procedures::Procedure v11 = procedures::resolve_procedure("acceptance");
  const auto& scheme = std::get<procedures::SchemeStep>(v11.steps[2].params).scheme;
  EXPECT_LT(procedures::targeted_scheme_duration_s(scheme, 1), 32 * 60.0);
}

// A known failure case: both versions fail the run and `measurement` of the estimate step.
void AcceptanceVersionsTest::expect_both_fail(const sim::SimOptions& sim,
                                              const std::string& measurement) {
  const RunOutcome v10 = run("acceptance-1.0", sim), v11 = run("acceptance", sim);
  EXPECT_EQ(v11.result.status, RunStatus::kFailed);
  EXPECT_EQ(verdicts(v11, "estimate").at(measurement), Verdict::kFail);
  EXPECT_EQ(verdicts(v10, "estimate").at(measurement), Verdict::kFail);
  EXPECT_EQ(v10.result.status, v11.result.status);
}

TEST_F(AcceptanceVersionsTest, EncoderDelayBeyondTheCompensableRangeFailsBoth) {
  sim::SimOptions sim;
  sim.encoder_delay_s = 3e-3;
  expect_both_fail(sim, "dt_ge_s");
}

TEST_F(AcceptanceVersionsTest, LargeHysteresisFailsBoth) {
  sim::SimOptions sim;
  sim.hysteresis_deg = 1e-3;
  expect_both_fail(sim, "hysteresis_acceptable");
}

TEST_F(AcceptanceVersionsTest, NonLinearStairFailsBoth) {
  // The apparent delay grows 1 us per deg/s: 11 us more at 12 deg/s than at 1 deg/s (1.1 detects
  // 2.7 us with 90 % probability after one block, `hilt plan`).
  sim::SimOptions sim;
  sim.encoder_delay_per_dps_s = 1e-6;
  expect_both_fail(sim, "linear");
}

TEST_F(AcceptanceVersionsTest, TenTimesNoisierUnitRunsToMaxCyclesAndRecordsTheTargetsNotMet) {
  sim::SimOptions sim;
  sim.gyro_arw_dpsh = 0.005;
  sim.accel_vrw_ug_rhz = 50;
  const RunOutcome v11 = run("acceptance", sim);
  const procedures::StepResult& scheme = scheme_step(v11);
  EXPECT_EQ(recorded(scheme, "blocks"), 4.0);
  EXPECT_EQ(scheme.status, StepStatus::kFailed);
  EXPECT_THAT(scheme.message,
              ::testing::HasSubstr("precision targets NOT met after 4 of at most 4"));
  EXPECT_EQ(verdicts(v11, "scheme").at("dt_ga_stderr_s"), Verdict::kFail);
  EXPECT_GT(recorded(scheme, "dt_ga_stderr_s"), 4e-6);
  EXPECT_EQ(v11.result.status, RunStatus::kFailed);
  EXPECT_NE(v11.result.status, RunStatus::kPassed);
}

}  // namespace
}  // namespace hilt::run
