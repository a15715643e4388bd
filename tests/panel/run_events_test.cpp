// The run engine's face interface (run::RunEvents): the same run_job `hilt run` uses, driven by a
// face that is neither the terminal nor HTTP. Prompts are answered by it, an abort is asked by it,
// and who did so, from where, is recorded with the run.
#include "harness/run/run_events.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "harness/run/run_job.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt::run {
namespace {

using ::testing::HasSubstr;

// A face that answers every prompt with `answer` and asks to abort once a step has run
// `abort_after_s` of rig time.
class ScriptedFace final : public RunEvents {
 public:
  procedures::PromptAnswer answer = procedures::PromptAnswer::kContinue;
  double abort_after_s = -1;
  std::vector<std::string> prompts;
  std::vector<std::string> started_steps;
  RunStarted started;
  int updates = 0;
  int finished = 0;

  void run_started(const RunStarted& r) override { started = r; }
  void step_started(const procedures::ProgressUpdate& u) override {
    started_steps.push_back(u.step_name);
  }
  void update(const procedures::ProgressUpdate& u) override {
    ++updates;
    if (abort_after_s >= 0 && u.done_s >= abort_after_s && u.step_index == 1) abort_ = true;
  }
  bool interactive() const override { return true; }
  PromptReply prompt(const std::string& message) override {
    prompts.push_back(message);
    return {answer, {"Ann", "bench 7"}, {}};
  }
  std::optional<Actor> abort_requested() override {
    if (abort_) return Actor{"Bob", "127.0.0.1:5555 (panel)"};
    return std::nullopt;
  }
  void run_finished(const RunOutcome&) override { ++finished; }

 private:
  bool abort_ = false;
};

class RunEventsTest : public ::testing::Test {
 protected:
  RunOutcome run(const std::string& steps, ScriptedFace& face) {
    const auto file = dir_.file("p.yaml");
    std::ofstream(file) << "procedure: events\nversion: \"1\"\nsteps:\n" << steps;
    RunRequest request;
    request.procedure = file.string();
    request.unit_serial = "SN-EV";
    request.operator_name = "Ann";
    request.db_path = db_path();
    request.client = "127.0.0.1:4444 (panel)";
    request.stop_signal = &no_signal_;
    return run_job(request, face);
  }
  std::filesystem::path db_path() const { return dir_.file("hilt.db"); }
  db::RunRecord record(db::RunId id) { return db::ResultsStore::open(db_path()).run(id); }

  testing::TempDir dir_;
  std::atomic<int> no_signal_{0};
};

TEST_F(RunEventsTest, PromptsGoToTheFaceAndWhoAnsweredIsRecorded) {
  ScriptedFace face;
  const RunOutcome outcome =
      run("  - prompt: {message: \"Unit mounted?\"}\n  - wait: {duration_s: 3}\n", face);
  EXPECT_EQ(outcome.result.status, hilt::RunStatus::kPassed) << outcome.result.reason;
  ASSERT_EQ(face.prompts.size(), 1u);
  EXPECT_EQ(face.prompts[0], "Unit mounted?");
  EXPECT_EQ(face.started.run, outcome.run);
  EXPECT_EQ(face.started.steps.size(), 2u);
  EXPECT_EQ(face.started.unit_serial, "SN-EV");
  EXPECT_EQ(face.started_steps.size(), 2u);
  EXPECT_GT(face.updates, 10);  // a 3 s wait polls every 50 ms
  EXPECT_EQ(face.finished, 1);
  const db::RunRecord r = record(outcome.run);
  ASSERT_EQ(r.events.size(), 2u);
  EXPECT_EQ(r.events[0].event.kind, "start");
  EXPECT_EQ(r.events[0].event.actor, "Ann");
  EXPECT_EQ(r.events[0].event.client, "127.0.0.1:4444 (panel)");
  EXPECT_EQ(r.events[1].event.kind, "prompt");
  EXPECT_EQ(r.events[1].event.client, "bench 7");
  EXPECT_EQ(r.events[1].event.detail, "\"Unit mounted?\": continue");
}

TEST_F(RunEventsTest, AnAbortAskedMidStepEndsTheRunAbortedByWhoAskedIt) {
  ScriptedFace face;
  face.abort_after_s = 20;
  const RunOutcome outcome =
      run("  - attitude: {enu: true, settle_s: 1}\n  - wait: {duration_s: 600}\n", face);
  EXPECT_EQ(outcome.result.status, hilt::RunStatus::kAborted);
  EXPECT_THAT(outcome.result.reason,
              HasSubstr("step 2 (wait): aborted by the operator Bob (127.0.0.1:5555 (panel))"));
  const db::RunRecord r = record(outcome.run);
  EXPECT_EQ(r.summary.status, hilt::RunStatus::kAborted);
  ASSERT_EQ(r.steps.size(), 2u);
  EXPECT_EQ(r.steps[1].status, hilt::StepStatus::kAborted);
  ASSERT_EQ(r.events.size(), 2u);
  EXPECT_EQ(r.events[1].event.kind, "abort");
  EXPECT_EQ(r.events[1].event.actor, "Bob");
  EXPECT_THAT(r.events[1].event.detail, HasSubstr("aborted by the operator Bob"));
}

TEST_F(RunEventsTest, APromptAnsweredAbortIsOneRecordedAbortByTheOperator) {
  ScriptedFace face;
  face.answer = procedures::PromptAnswer::kAbort;
  const RunOutcome outcome =
      run("  - prompt: {message: \"Table area clear?\"}\n  - wait: {duration_s: 3}\n", face);
  EXPECT_EQ(outcome.result.status, hilt::RunStatus::kAborted);
  EXPECT_THAT(outcome.result.reason,
              HasSubstr("the operator Ann (bench 7) stopped the run at \"Table area clear?\""));
  const db::RunRecord r = record(outcome.run);
  ASSERT_EQ(r.events.size(), 2u);  // start, prompt (the abort is that answer)
  EXPECT_EQ(r.events[1].event.detail, "\"Table area clear?\": abort");
}

}  // namespace
}  // namespace hilt::run
