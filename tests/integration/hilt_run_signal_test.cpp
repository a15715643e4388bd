// Ctrl-C and SIGTERM reach `hilt run` as a process, also when it starts with SIGINT ignored (a
// background job of a non-interactive shell, a CI runner): the run is aborted at its next poll,
// the rig stopped, the steps done so far kept, and the exit code is 2.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "db/results_store.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt {
namespace {

using testing::ChildProcess;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

class HiltRunSignalTest : public ::testing::TestWithParam<int> {
 protected:
  testing::TempDir tmp_{"hilt-run-signal"};
  const std::filesystem::path dir_ = tmp_.path();
};

TEST_P(HiltRunSignalTest, SignalInTheMiddleAbortsTheRunAndKeepsItsSteps) {
  const int sig = GetParam();
  const std::string db = (dir_ / "hilt.db").string();
  // The full acceptance procedure on the in-process simulated rig: several seconds of wall time.
  ChildProcess run({HILT_EXE, "run", "--yes", "--db", db},
                   {.merge_stderr = true, .ignore_sigint = true});
  bool in_scheme = false;
  std::string seen;
  while (auto line = run.read_line(60s)) {
    seen += *line + '\n';
    // The first capture step is under way: the table is turning.
    if (line->find("step 2/") != std::string::npos) {
      in_scheme = true;
      break;
    }
  }
  ASSERT_TRUE(in_scheme) << seen;
  run.signal(sig);
  const std::string rest = run.read_all(60s);
  const std::optional<int> code = run.wait(30s);
  ASSERT_TRUE(code.has_value()) << "hilt run did not end after the signal";
  EXPECT_EQ(*code, 2) << seen << rest;
  EXPECT_THAT(rest, HasSubstr(sig == SIGINT ? "interrupted by SIGINT" : "interrupted by SIGTERM"));
  EXPECT_THAT(rest, HasSubstr("all axes stopped"));

  db::ResultsStore store = db::open_existing(db);
  const std::vector<db::RunSummary> runs = store.history({});
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].status, RunStatus::kAborted);
  EXPECT_THAT(runs[0].reason, HasSubstr(sig == SIGINT ? "SIGINT" : "SIGTERM"));
  const db::RunRecord record = store.run(runs[0].id);
  ASSERT_GE(record.steps.size(), 2u);
  EXPECT_EQ(record.steps.back().status, StepStatus::kAborted);
  for (std::size_t i = 0; i + 1 < record.steps.size(); ++i) {
    EXPECT_NE(record.steps[i].status, StepStatus::kAborted) << record.steps[i].name;
  }
}

INSTANTIATE_TEST_SUITE_P(SigintAndSigterm, HiltRunSignalTest, ::testing::Values(SIGINT, SIGTERM),
                         [](const ::testing::TestParamInfo<int>& info) {
                           return std::string(info.param == SIGINT ? "Sigint" : "Sigterm");
                         });

}  // namespace
}  // namespace hilt
