// Retries by policy against `hilt sim` as separate hardware (docs/procedures.md, "Retries"): the
// unit's line is cut once in the middle of the first scheme (drill 9, loopback TCP); the scheme's
// retry policy runs it again and the run passes with both attempts recorded; without the policy
// the same drill aborts the run.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "procedures/builtin_procedures.hpp"
#include "tests/integration/hilt_sim_fixture.hpp"

namespace hilt {
namespace {

class RetryDrillTest : public HiltSimRunTest {
 protected:
  std::vector<std::string> extra_sim_args() const override {
    return {"--unit-line-drop-at", std::to_string(kMidSchemeQuickWatch), "--unit-line-down-s", "2"};
  }
  UnitLine unit_line() const override { return UnitLine::kTcp; }
  bool quick_foreign_master_watch() const override { return true; }

  // ci-acceptance with `policy` on its scheme.
  std::vector<std::string> run_with(const std::string& policy) {
    std::string text;
    for (const procedures::BuiltinProcedure& b : procedures::builtin_procedures())
      if (b.name == "ci-acceptance") text = std::string(b.text);
    const std::string scheme = "  - scheme:\n";
    text.replace(text.find(scheme), scheme.size(), scheme + "      retry: " + policy + "\n");
    const std::filesystem::path file = dir_ / "ci-retry.yaml";
    std::ofstream(file) << text;
    std::vector<std::string> args = run_args();
    args[2] = file.string();
    return args;
  }
};

TEST_F(RetryDrillTest, ALineCutOnceInTheSchemeIsRetriedAndTheRunPasses) {
  ChildProcess run(run_with("{attempts: 2, on: [unit_link_lost]}"));
  const std::optional<int> code = run.wait(150s);
  ASSERT_TRUE(code) << "hilt run hung";
  EXPECT_EQ(*code, 0) << run.out() << run.err();
  db::ResultsStore store = db::ResultsStore::open(db_);
  const db::RunRecord record = store.run(store.history().at(0).id);
  EXPECT_EQ(record.summary.status, RunStatus::kPassed) << record.summary.reason;
  const db::StepRecord& scheme = record.steps.at(2);
  EXPECT_THAT(scheme.message, HasSubstr("attempt 1 retried (unit_link_lost): unit link lost"));
  double attempts = 0;
  for (const db::MeasurementRecord& m : scheme.measurements)
    if (m.measurement.name == "attempts") attempts = m.measurement.value;
  EXPECT_EQ(attempts, 2.0) << scheme.name;
  // The first attempt's capture is kept beside the one the estimate analysed.
  int captures = 0;
  for (const db::ArtifactRecord& a : record.artifacts) captures += a.artifact.kind == "capture";
  EXPECT_EQ(captures, 2);
  const testing::ProgramResult show = testing::run_program(
      {kHilt, "show", std::to_string(record.summary.id), "--db", db_.string()});
  EXPECT_THAT(show.out, HasSubstr("attempt 1 retried (unit_link_lost)"));
}

}  // namespace
}  // namespace hilt
