// `hilt plan` as a process: the JSON scripts read, the targeted scheme's blocks at the
// station's unit grade, the inverse (--target), the noise measured in a capture (--noise-from) and
// bad input (exit 2, naming what).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/support/child_process.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt::cli {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

using Result = hilt::testing::ProgramResult;
using namespace std::chrono_literals;

// `hilt ARGS` through the shell, in `dir`.
Result run_hilt(const std::string& args, const fs::path& dir) {
  return hilt::testing::run_program({"/bin/sh", "-c", "'" HILT_EXE "' " + args}, 120s,
                                    {.cwd = dir});
}

// The built-in simulated station with the unit grade's random walks `scale` times the ICD's.
std::string station_with_grade(double scale) {
  std::ostringstream s;
  s << "station: graded\nturntable:\n  type: simulated\nunit:\n  link: sim\n  grade: "
       "{gyro_arw_dpsh: "
    << 0.0005 * scale << ", accel_vrw_ug_rhz: " << 5 * scale
    << "}\nsite: {latitude_deg: 40, longitude_deg: 116, height_m: 50, table_zero_azimuth_deg: 0}\n"
       "limits:\n  outer: {max_rate_dps: 100, max_accel_dps2: 200}\n"
       "  middle: {max_rate_dps: 100, max_accel_dps2: 200}\n"
       "  inner: {max_rate_dps: 100, max_accel_dps2: 200}\n";
  return s.str();
}

TEST(HiltPlan, JsonOfTheDefaultAcceptance) {
  const testing::TempDir dir("hilt-plan");
  const Result r = run_hilt("plan --json", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["procedure"]["version"], "1.1");
  // The ICD grade: one block of the targeted scheme, about 38 min of rig time in all.
  EXPECT_GT(j["rig_time_s"].get<double>(), 30 * 60);
  EXPECT_LT(j["rig_time_s"].get<double>(), 45 * 60);
  const double ge = j["measurements"]["dt_ge_s"]["stderr_s"].get<double>();
  const double ga = j["measurements"]["dt_ga_s"]["stderr_s"].get<double>();
  EXPECT_GT(ge, 0.05e-6);
  EXPECT_LT(ge, 0.5e-6);  // the target
  EXPECT_GT(ga, 1e-6);
  EXPECT_LT(ga, 4e-6);
  EXPECT_GT(j["measurements"]["linear"]["min_detectable_delay_change_s"].get<double>(), 0);
  EXPECT_EQ(j["estimate_step"], 4);
  const nlohmann::json& scheme = j["steps"][2];
  EXPECT_EQ(scheme["targeted"], true);
  EXPECT_EQ(scheme["blocks"], 1);
  EXPECT_EQ(scheme["targets_met"], true);
}

TEST(HiltPlan, NoisierGradeNeedsMoreBlocksAndTenTimesMissesTheTargets) {
  const testing::TempDir dir("hilt-plan");
  std::ofstream(dir.file("x3.yaml")) << station_with_grade(3);
  std::ofstream(dir.file("x10.yaml")) << station_with_grade(10);
  const Result r3 = run_hilt("plan --json --station x3.yaml", dir.path());
  ASSERT_EQ(r3.exit_code, 0) << r3.err;
  const nlohmann::json j3 = nlohmann::json::parse(r3.out);
  EXPECT_EQ(j3["steps"][2]["blocks"], 3);  // dt_ga 5.9 us / sqrt(blocks) <= 4 us
  EXPECT_EQ(j3["steps"][2]["targets_met"], true);
  const Result r10 = run_hilt("plan --station x10.yaml", dir.path());
  ASSERT_EQ(r10.exit_code, 0) << r10.err;
  EXPECT_THAT(r10.out, HasSubstr("NOT met within max_cycles 4"));
  EXPECT_THAT(r10.out, HasSubstr("fewest cycles per rate that meet them (as blocks): 24"));
}

TEST(HiltPlan, InverseOfAPlainSchemeAndTheNoiseOfACapture) {
  const testing::TempDir dir("hilt-plan");
  const Result r = run_hilt("plan acceptance-1.0 --target dt_ga_s=1e-6 --json", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["rig_time_s"].get<double>(), 7700, 60);  // 2 h 8 min
  EXPECT_EQ(j["steps"][2]["blocks_needed"], 4);          // 1.97 us / sqrt(4) <= 1 us
  // A capture of a 3x noisier unit: the plan takes its random walks.
  ASSERT_EQ(
      run_hilt("run ci-acceptance --yes --db hilt.db --sim-gyro-arw 0.0015 --sim-accel-vrw 15",
               dir.path())
          .exit_code,
      0);
  const Result n = run_hilt("plan --json --noise-from hilt-runs/run-1/capture.rins", dir.path());
  ASSERT_EQ(n.exit_code, 0) << n.err;
  const nlohmann::json jn = nlohmann::json::parse(n.out);
  EXPECT_NEAR(jn["noise"]["gyro_arw_dpsh"].get<double>(), 0.0015, 0.0003);
  EXPECT_NEAR(jn["noise"]["accel_vrw_ug_rhz"].get<double>(), 15, 2);
  EXPECT_EQ(jn["steps"][2]["blocks"], 3);
}

TEST(HiltPlan, BadInputIsExitTwoNamingWhat) {
  const testing::TempDir dir("hilt-plan");
  Result r = run_hilt("plan --target dt_ge=1e-6", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--target dt_ge=1e-6: give NAME=STDERR"));
  r = run_hilt("plan nosuch", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("no built-in procedure of that name"));
  r = run_hilt("plan --noise-from missing.rins", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("missing.rins"));
  std::ofstream(dir.file("bad.yaml")) << station_with_grade(-1);
  r = run_hilt("plan --station bad.yaml", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("bad.yaml:6:26: unit.grade.gyro_arw_dpsh"));
  EXPECT_THAT(r.err, HasSubstr("gyro_arw_dpsh"));
}

}  // namespace
}  // namespace hilt::cli
