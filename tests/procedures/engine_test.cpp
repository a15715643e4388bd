// The step engine on a fake rig (tests/procedures/fake_rig.hpp): step order, recording, verdicts,
// compensation, and the safe stop on every abort path.
#include "procedures/engine.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <csignal>
#include <fstream>

#include "fake_rig.hpp"
#include "procedures/loader.hpp"
#include "rins_io/capture_reader.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt::procedures {
namespace {

using testing::FakeRig;
using ::testing::HasSubstr;
using testing::MemoryRecorder;

constexpr double kPaperGeS = 3.5e-4;
constexpr double kPaperGaS = 5.2e-4;

const char* const kShort = R"(procedure: short
version: "1"
steps:
  - attitude: {enu: true, settle_s: 1}
  - nav_reset: {settle_s: 1}
  - scheme: {inner_rates_dps: [12, 30], cycles: 1, rest_s: 1}
  - estimate:
      limits:
        - {measurement: frame_loss_pct, high: 0.1}
        - {measurement: crc_error_pct, high: 0.01}
        - {measurement: dt_ge_s, max_abs: 2.0e-3}
        - {measurement: dt_ga_s, max_abs: 2.0e-3}
        - {measurement: linear, expected: true}
  - compensate: {}
  - verify:
      inner_rate_dps: 30
      limits:
        - {measurement: dt_ge_s, max_abs: 10.0e-6}
        - {measurement: dt_ga_s, max_abs: 20.0e-6}
  - prompt: {message: Remove the unit}
)";

class EngineTest : public ::testing::Test {
 protected:
  void SetUp() override {
    options_.capture_dir = dir_;
    // Before compensation the fake unit "has" the paper's delays; after, residuals of 1 us.
    options_.analyser = [this](const std::filesystem::path& path) {
      analysed_.push_back(path);
      MeasuredSet set;
      const bool verify = path.filename().string().find("verify") != std::string::npos;
      set.add(measurement::kDtGe, verify ? 1e-6 : ge_s_, 1e-7);
      set.add(measurement::kDtGa, verify ? -2e-6 : kPaperGaS, 1e-6);
      set.add_bool(measurement::kLinear, true);
      return set;
    };
  }
  RunResult run(const std::string& text) {
    procedure_ = parse_procedure(text, "test.yaml");
    return run_procedure(procedure_, rig_, recorder_, progress_, options_);
  }

  hilt::testing::TempDir tmp_{"hilt-engine"};
  const std::filesystem::path dir_ = tmp_.path();
  FakeRig rig_;
  MemoryRecorder recorder_;
  Progress progress_;
  EngineOptions options_;
  Procedure procedure_;
  double ge_s_ = kPaperGeS;
  std::vector<std::filesystem::path> analysed_;
};

TEST_F(EngineTest, PassingRunRecordsEveryStep) {
  const RunResult result = run(kShort);
  EXPECT_EQ(result.status, RunStatus::kPassed) << result.reason;
  ASSERT_EQ(recorder_.steps.size(), 7u);
  for (const auto& s : recorder_.steps) EXPECT_TRUE(s.finished) << s.name;
  EXPECT_EQ(recorder_.steps[0].status, StepStatus::kPassed);  // attitude verified
  EXPECT_EQ(recorder_.steps[1].status, StepStatus::kDone);
  EXPECT_EQ(recorder_.steps[3].status, StepStatus::kPassed);
  EXPECT_EQ(recorder_.steps[6].status, StepStatus::kSkipped);  // prompt, not interactive
  // The turntable went to ENU: outer axis from 10 deg to 0.
  EXPECT_DOUBLE_EQ(rig_.table.position[0], 0.0);
  // Commands in order: NAV_RESET, then SET_SCHEME/START per rate, then compensation with the
  // estimates, then the verification scheme, then STOP of the safe end.
  ASSERT_EQ(rig_.nav_resets, 1);
  ASSERT_TRUE(rig_.compensation);
  EXPECT_DOUBLE_EQ(rig_.compensation->encoder_delay_s, kPaperGeS);
  EXPECT_DOUBLE_EQ(rig_.compensation->accel_delay_s, kPaperGaS);
  int schemes = 0;
  for (const auto& c : rig_.received)
    if (const auto* s = std::get_if<rins_io::SetScheme>(&c)) {
      ++schemes;
      EXPECT_EQ(s->inner_cycles, 1);
    }
  EXPECT_EQ(schemes, 3);
  EXPECT_EQ(rig_.stops_received, 1);
  EXPECT_FALSE(rig_.table.enabled);
  EXPECT_GE(rig_.table.disables, 1);
  // Two capture phases, recorded as artifacts of their kinds.
  ASSERT_EQ(recorder_.artifacts.size(), 2u);
  EXPECT_EQ(recorder_.artifacts[0].first, ArtifactKind::kCapture);
  EXPECT_EQ(recorder_.artifacts[0].second.filename(), "capture.rins");
  EXPECT_EQ(recorder_.artifacts[1].first, ArtifactKind::kVerifyCapture);
  EXPECT_EQ(recorder_.artifacts[1].second.filename(), "capture-verify.rins");
  // Each was announced when it opened, before anything was written to it.
  EXPECT_EQ(recorder_.begun_artifacts, recorder_.artifacts);
  ASSERT_EQ(analysed_.size(), 2u);
  EXPECT_EQ(analysed_[0], recorder_.artifacts[0].second);
}

TEST_F(EngineTest, CaptureHoldsTheBytesOfThePhase) {
  run(kShort);
  const rins_io::NavCapture capture = rins_io::read_nav_capture(recorder_.artifacts[0].second);
  const Judged* frames = recorder_.find("estimate", "nav_frames");
  ASSERT_NE(frames, nullptr);
  EXPECT_EQ(static_cast<double>(capture.stats.nav), frames->measurement.value);
  // Two schemes (12 and 30 deg/s, one cycle) with 1 s rest each, at 200 Hz.
  const double expected_s =
      scheme_duration_s(12, 1, 30, 180) + scheme_duration_s(30, 1, 30, 180) + 2;
  EXPECT_NEAR(static_cast<double>(capture.stats.nav) / 200.0, expected_s, 1.0);
  EXPECT_EQ(capture.stats.crc_errors, 0u);
  EXPECT_EQ(recorder_.find("estimate", "frame_loss_pct")->measurement.value, 0.0);
  // rins_io's capture writer leaves a complete JSON sidecar beside it.
  std::filesystem::path sidecar = recorder_.artifacts[0].second;
  sidecar.replace_extension(".json");
  std::ifstream in(sidecar);
  const std::string json((std::istreambuf_iterator<char>(in)), {});
  EXPECT_THAT(json, HasSubstr("\"complete\": true"));
}

TEST_F(EngineTest, DelayBeyondTheCompensableRangeFails) {
  ge_s_ = 3e-3;
  const RunResult result = run(kShort);
  EXPECT_EQ(result.status, RunStatus::kFailed);
  const Judged* ge = recorder_.find("estimate", "dt_ge_s");
  ASSERT_NE(ge, nullptr);
  EXPECT_EQ(ge->measurement.verdict, Verdict::kFail);
  EXPECT_DOUBLE_EQ(*ge->measurement.high, 2e-3);
  EXPECT_EQ(recorder_.steps[3].status, StepStatus::kFailed);
  EXPECT_THAT(recorder_.steps[3].message, HasSubstr("dt_ge_s"));
  EXPECT_THAT(result.reason, HasSubstr("step 4 (estimate) failed"));
  EXPECT_EQ(recorder_.find("estimate", "dt_ga_s")->measurement.verdict, Verdict::kPass);
}

TEST_F(EngineTest, CrcErrorsFailTheDataQualityLimit) {
  rig_.corrupt_every_100th = true;
  const RunResult result = run(kShort);
  EXPECT_EQ(result.status, RunStatus::kFailed);
  const Judged* crc = recorder_.find("estimate", "crc_error_pct");
  ASSERT_NE(crc, nullptr);
  EXPECT_NEAR(crc->measurement.value, 1.0, 0.05);  // one frame in a hundred
  EXPECT_EQ(crc->measurement.verdict, Verdict::kFail);
  // A corrupted frame is also a lost frame.
  EXPECT_NEAR(recorder_.find("estimate", "frame_loss_pct")->measurement.value, 1.0, 0.05);
}

TEST_F(EngineTest, WrongTableZeroShowsInTheAttitudeCheckAndStopsTheRun) {
  rig_.true_zero_azimuth_deg = 0.5;  // the station says 0
  const RunResult result = run(kShort);
  EXPECT_EQ(result.status, RunStatus::kFailed);
  ASSERT_EQ(recorder_.steps.size(), 1u);
  const Judged* heading = recorder_.find("attitude", "heading_error_deg");
  ASSERT_NE(heading, nullptr);
  EXPECT_NEAR(heading->measurement.value, 0.5, 1e-9);
  EXPECT_EQ(heading->measurement.verdict, Verdict::kFail);
  EXPECT_THAT(result.reason, HasSubstr("table_zero_azimuth_deg"));
  for (const auto& c : rig_.received)  // no scheme was set or started
    EXPECT_TRUE(std::holds_alternative<rins_io::Stop>(c));
  EXPECT_EQ(rig_.stops_received, 1);
}

TEST_F(EngineTest, TableZeroAzimuthOfTheStationIsApplied) {
  rig_.true_zero_azimuth_deg = 30;
  options_.site.table_zero_azimuth_deg = 30;
  const RunResult result = run(kShort);
  EXPECT_EQ(result.status, RunStatus::kPassed) << result.reason;
  EXPECT_DOUBLE_EQ(rig_.table.position[0], 330.0);  // heading 0 = table at -30 deg
}

TEST_F(EngineTest, SignalAbortsInTheMiddleOfASchemeAndLeavesTheRigSafe) {
  std::atomic<int> stop{0};
  options_.stop_signal = &stop;
  rig_.on_time = [&](double t) {
    if (t > 100) stop = SIGINT;
  };
  const RunResult result = run(kShort);
  EXPECT_EQ(result.status, RunStatus::kAborted);
  EXPECT_THAT(result.reason, HasSubstr("step 3"));
  EXPECT_THAT(result.reason, HasSubstr("interrupted by SIGINT"));
  ASSERT_EQ(recorder_.steps.size(), 3u);
  EXPECT_EQ(recorder_.steps[2].status, StepStatus::kAborted);
  EXPECT_TRUE(recorder_.steps[2].finished);
  EXPECT_GE(rig_.table.stops, 1);
  EXPECT_FALSE(rig_.table.enabled);
  EXPECT_EQ(rig_.stops_received, 1);
  // The partial capture is kept and referenced.
  ASSERT_EQ(result.artifacts.size(), 1u);
  EXPECT_EQ(recorder_.artifacts.size(), 1u);
  EXPECT_GT(std::filesystem::file_size(result.artifacts[0].second), 80u * 200 * 50);
}

TEST_F(EngineTest, LostLinkAborts) {
  rig_.link_lost_at_s = 50;
  const RunResult result = run(kShort);
  EXPECT_EQ(result.status, RunStatus::kAborted);
  EXPECT_THAT(result.reason, HasSubstr("unit link lost: no NAV frame for 2"));
  EXPECT_FALSE(rig_.table.enabled);
}

// The scheme step of kShort with a retry policy.
std::string with_retry(const std::string& on) {
  std::string text = kShort;
  const std::string scheme = "  - scheme: {inner_rates_dps: [12, 30], cycles: 1, rest_s: 1}\n";
  text.replace(text.find(scheme), scheme.size(),
               "  - scheme: {inner_rates_dps: [12, 30], cycles: 1, rest_s: 1, retry: {attempts: 2, "
               "on: [" +
                   on + "]}}\n");
  return text;
}

// The unit link is cut for 3 s, `seconds` after the n-th START_SCHEME.
void cut_link_in_scheme(FakeRig& rig, int scheme, double seconds = 5, double down_s = 3) {
  rig.on_time = [&rig, scheme, seconds, down_s](double now) {
    int starts = 0;
    for (const rins_io::Command& c : rig.received)
      starts += std::holds_alternative<rins_io::StartScheme>(c);
    if (starts == scheme && rig.link_cuts.size() < static_cast<std::size_t>(scheme))
      rig.link_cuts.push_back({now + seconds, now + seconds + down_s});
  };
}

TEST_F(EngineTest, ASchemeWhoseLinkIsCutOnceIsRetriedAndTheRunPasses) {
  cut_link_in_scheme(rig_, 1);
  const RunResult result = run(with_retry("unit_link_lost, unit_restart"));
  ASSERT_EQ(result.status, RunStatus::kPassed) << result.reason;
  ASSERT_EQ(rig_.link_cuts.size(), 1u);
  const std::vector<StepAttempt>& attempts = result.steps.at(2).attempts;
  ASSERT_EQ(attempts.size(), 2u);
  EXPECT_EQ(attempts[0].number, 1);
  EXPECT_EQ(attempts[0].retried, "unit_link_lost");
  EXPECT_THAT(attempts[0].message, HasSubstr("unit link lost: no NAV frame for 2"));
  EXPECT_EQ(attempts[1].number, 2);
  EXPECT_EQ(attempts[1].retried, "");
  // Recorded with the step: the data measurement `attempts` and why the first one ended.
  const MemoryRecorder::StepRecord& scheme = recorder_.steps.at(2);
  EXPECT_EQ(scheme.status, StepStatus::kDone);
  EXPECT_THAT(scheme.message, HasSubstr("attempt 1 retried (unit_link_lost): unit link lost"));
  const Judged* recorded = recorder_.find(scheme.name, "attempts");
  ASSERT_NE(recorded, nullptr);
  EXPECT_EQ(recorded->measurement.value, 2.0);
  EXPECT_EQ(recorded->measurement.verdict, Verdict::kNone);
  // The first attempt's capture is kept; the estimate analyses the second attempt's alone.
  ASSERT_GE(recorder_.artifacts.size(), 3u);
  EXPECT_EQ(recorder_.artifacts[0].second.filename(), "capture.rins");
  EXPECT_EQ(recorder_.artifacts[1].second.filename(), "capture-2.rins");
  ASSERT_FALSE(analysed_.empty());
  EXPECT_EQ(analysed_.front().filename(), "capture-2.rins");
  // The unit's scheme was stopped before the retry and run again from its first rate.
  int set_schemes = 0;
  for (const rins_io::Command& c : rig_.received)
    set_schemes += std::holds_alternative<rins_io::SetScheme>(c);
  EXPECT_GE(set_schemes, 3);  // at least one of the first attempt, both of the second, the verify's
  EXPECT_GE(rig_.stops_received, 2);  // before the retry, and the safe stop at the end
}

TEST_F(EngineTest, ALostLinkIsNotRetriedWhenThePolicyNamesOnlyRestarts) {
  cut_link_in_scheme(rig_, 1);
  const RunResult result = run(with_retry("unit_restart"));
  EXPECT_EQ(result.status, RunStatus::kAborted);
  EXPECT_THAT(result.reason, HasSubstr("unit link lost"));
  EXPECT_TRUE(result.steps.at(2).attempts.empty());
  EXPECT_FALSE(rig_.table.enabled);
}

TEST_F(EngineTest, ASecondCutAfterTheLastAttemptAborts) {
  procedure_ = parse_procedure(with_retry("unit_link_lost"), "test.yaml");
  // Cuts in both attempts: the second ends the run (attempts: 2 in all).
  FakeRig twice;
  MemoryRecorder recorder;
  twice.on_time = [&twice](double now) {
    int starts = 0;
    for (const rins_io::Command& c : twice.received)
      starts += std::holds_alternative<rins_io::StartScheme>(c);
    const std::size_t cuts = twice.link_cuts.size();
    if ((starts == 1 && cuts == 0) || (starts == 3 && cuts == 1))
      twice.link_cuts.push_back({now + 5, now + 8});
  };
  const RunResult result = run_procedure(procedure_, twice, recorder, progress_, options_);
  EXPECT_EQ(result.status, RunStatus::kAborted);
  EXPECT_THAT(result.reason, HasSubstr("unit link lost"));
  ASSERT_EQ(result.steps.at(2).attempts.size(), 1u);
  EXPECT_EQ(result.steps.at(2).attempts[0].retried, "unit_link_lost");
  EXPECT_EQ(recorder.steps.at(2).status, StepStatus::kAborted);
  EXPECT_FALSE(twice.table.enabled);
}

TEST_F(EngineTest, AFailedLimitIsNeverRetried) {
  ge_s_ = 3e-3;  // beyond the compensable range: the estimate fails
  const RunResult result = run(with_retry("unit_link_lost, unit_restart"));
  EXPECT_EQ(result.status, RunStatus::kFailed);
  ASSERT_EQ(result.steps.at(2).attempts.size(), 1u);  // the one attempt, completed
  EXPECT_EQ(result.steps.at(2).attempts[0].retried, "");
  EXPECT_EQ(recorder_.find(recorder_.steps.at(2).name, "attempts"), nullptr);  // not retried
}

TEST_F(EngineTest, TurntableFaultAborts) {
  rig_.on_time = [&](double t) {
    if (t > 30) rig_.table.fault_code = 7;
  };
  const RunResult result = run(kShort);
  EXPECT_EQ(result.status, RunStatus::kAborted);
  EXPECT_THAT(result.reason, HasSubstr("turntable: controller fault 7"));
}

TEST_F(EngineTest, RefusedCommandAbortsWithTheReason) {
  rig_.refuse_command = static_cast<std::uint8_t>(rins_io::MessageId::kNavReset);
  const RunResult result = run(kShort);
  EXPECT_EQ(result.status, RunStatus::kAborted);
  EXPECT_THAT(result.reason, HasSubstr("step 2 (navigation reset): the unit refused NAV_RESET"));
}

TEST_F(EngineTest, OperatorPromptAnswers) {
  int asked = 0;
  options_.prompt = [&](const std::string& message) {
    ++asked;
    EXPECT_EQ(message, "Remove the unit");
    return PromptAnswer::kAbort;
  };
  const RunResult result = run(kShort);
  EXPECT_EQ(asked, 1);
  EXPECT_EQ(result.status, RunStatus::kAborted);
  EXPECT_THAT(result.reason, HasSubstr("the operator stopped the run"));
}

TEST_F(EngineTest, MissingEstimateSkipsCompensationAndVerification) {
  options_.analyser = [](const std::filesystem::path&) {
    MeasuredSet set;
    set.missing_reasons.push_back("gyro_encoder: no turn-rounds");
    return set;
  };
  const RunResult result = run(kShort);
  EXPECT_EQ(result.status, RunStatus::kFailed);
  EXPECT_EQ(recorder_.steps[4].status, StepStatus::kFailed);   // compensate
  EXPECT_EQ(recorder_.steps[5].status, StepStatus::kSkipped);  // verify
  EXPECT_THAT(recorder_.find("estimate", "dt_ge_s")->note, HasSubstr("no turn-rounds"));
  EXPECT_FALSE(rig_.compensation);
}

class CountingProgress final : public Progress {
 public:
  void step_started(const ProgressUpdate& u) override { started.push_back(u); }
  void update(const ProgressUpdate& u) override {
    last = u;
    ++updates;
  }
  std::vector<ProgressUpdate> started;
  ProgressUpdate last;
  int updates = 0;
};

TEST_F(EngineTest, ProgressReportsRigTimeAgainstTheExpected) {
  CountingProgress progress;
  procedure_ =
      parse_procedure("procedure: p\nversion: 1\nsteps:\n  - wait: {duration_s: 30}\n", "p.yaml");
  run_procedure(procedure_, rig_, recorder_, progress, options_);
  ASSERT_EQ(progress.started.size(), 1u);
  EXPECT_DOUBLE_EQ(progress.started[0].expected_s, 30.0);
  EXPECT_NEAR(progress.last.done_s, 30.0, 0.1);
  EXPECT_GT(progress.last.frames, 30u * 200);
  EXPECT_GT(progress.updates, 100);
}

}  // namespace
}  // namespace hilt::procedures
