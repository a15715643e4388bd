// kill -9 of a writer in the middle of a run: the file passes integrity_check, holds every step and
// measurement the writer had committed (it reports each commit through a pipe as it returns), and
// the run is marked interrupted at the next open.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <set>
#include <sstream>

#include "db/results_store.hpp"
#include "tests/db/temp_dir.hpp"

namespace hilt::db {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

constexpr int kMeasurementsPerStep = 40;
constexpr int kStepsBeforeKill = 3;  // kill once this many steps are committed, mid-step
constexpr int kKillRounds = 3;

void write_line(int fd, const std::string& line) {
  const std::string text = line + "\n";
  if (write(fd, text.data(), text.size()) != static_cast<ssize_t>(text.size())) _exit(3);
}

// The writer child: runs forever until killed, reporting each commit after it returned.
[[noreturn]] void writer_child(const std::filesystem::path& path, int fd) {
  try {
    ResultsStore store = ResultsStore::open(path);
    const RunId run = store.begin_run(testing::sample_run_start(store));
    write_line(fd, "R " + std::to_string(run));
    for (int index = 0;; ++index) {
      const StepId step = store.begin_step(run, index, "rotation " + std::to_string(index));
      for (int i = 0; i < kMeasurementsPerStep; ++i) {
        const MeasurementId m = store.add_measurement(run, step,
                                                      {.name = "stair_deg",
                                                       .value = 7e-4 * i,
                                                       .unit = "deg",
                                                       .high = 1e-2,
                                                       .verdict = Verdict::kPass});
        write_line(fd, "M " + std::to_string(m));
      }
      store.finish_step(step, StepStatus::kPassed, "");
      write_line(fd, "S " + std::to_string(step));
    }
  } catch (const std::exception& e) {
    write_line(fd, std::string("E ") + e.what());
    _exit(2);
  }
}

struct Committed {
  RunId run = 0;
  std::set<MeasurementId> measurements;
  std::set<StepId> steps;
};

TEST(Crash, KilledWriterLosesNothingCommittedAndIsMarkedInterrupted) {
  TempDir dir;
  const auto path = dir.file("hilt.db");
  { ResultsStore init = ResultsStore::open(path); }  // schema exists before the children start
  std::vector<Committed> rounds;
  for (int round = 0; round < kKillRounds; ++round) {
    int fds[2];
    ASSERT_EQ(pipe(fds), 0);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      close(fds[0]);
      writer_child(path, fds[1]);
    }
    close(fds[1]);
    Committed committed;
    std::string buffer;
    char chunk[4096];
    const auto consume_lines = [&] {
      std::size_t eol;
      while ((eol = buffer.find('\n')) != std::string::npos) {
        std::istringstream line(buffer.substr(0, eol));
        buffer.erase(0, eol + 1);
        char kind = 0;
        std::int64_t id = 0;
        line >> kind >> id;
        EXPECT_NE(kind, 'E') << line.str();
        if (kind == 'R') committed.run = id;
        if (kind == 'M') committed.measurements.insert(id);
        if (kind == 'S') committed.steps.insert(id);
      }
    };
    bool killed = false;
    while (!killed) {
      const ssize_t n = read(fds[0], chunk, sizeof chunk);
      ASSERT_GT(n, 0) << "writer child ended early";
      buffer.append(chunk, static_cast<std::size_t>(n));
      consume_lines();
      // Mid-step: some steps done and a few measurements into the next one (the child is busy
      // inserting while the signal lands).
      if (committed.steps.size() >= kStepsBeforeKill + static_cast<std::size_t>(round) &&
          committed.measurements.size() % kMeasurementsPerStep > 5) {
        // Freeze the writer first and read every report it wrote, so that at most the one commit
        // in flight is unreported when SIGKILL lands (the child runs on while we read otherwise).
        ASSERT_EQ(kill(child, SIGSTOP), 0);
        int stopped = 0;
        ASSERT_EQ(waitpid(child, &stopped, WUNTRACED), child);
        ASSERT_EQ(fcntl(fds[0], F_SETFL, O_NONBLOCK), 0);
        ssize_t more;
        while ((more = read(fds[0], chunk, sizeof chunk)) > 0) {
          buffer.append(chunk, static_cast<std::size_t>(more));
        }
        consume_lines();
        ASSERT_EQ(kill(child, SIGKILL), 0);
        killed = true;
      }
    }
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status));
    EXPECT_EQ(WTERMSIG(status), SIGKILL);
    close(fds[0]);
    rounds.push_back(std::move(committed));

    const CheckResult check = check_database(path);
    EXPECT_TRUE(check.ok) << (check.problems.empty() ? "" : check.problems[0]);
  }

  ResultsStore store = open_existing(path);
  // Each writer's open marked the run its predecessor left; this open marks the last one.
  EXPECT_THAT(store.open_report().interrupted_runs, ::testing::ElementsAre(rounds.back().run));
  for (const Committed& committed : rounds) {
    const RunRecord r = store.run(committed.run);
    EXPECT_EQ(r.summary.status, RunStatus::kInterrupted);
    EXPECT_THAT(r.summary.reason, HasSubstr("is gone"));
    std::set<MeasurementId> stored;
    std::string last_record;  // the latest step start/end or measurement time
    int unreported_steps = 0;
    int interrupted_steps = 0;
    for (const StepRecord& step : r.steps) {
      last_record = std::max({last_record, step.start_utc, step.end_utc});
      if (committed.steps.count(step.id)) {
        EXPECT_EQ(step.status, StepStatus::kPassed);
        EXPECT_EQ(step.measurements.size(), static_cast<std::size_t>(kMeasurementsPerStep));
      } else {
        ++unreported_steps;
        // A step the writer had not reported finished: interrupted, or finished just before the
        // kill landed between the commit and the report.
        EXPECT_THAT(step.status, ::testing::AnyOf(StepStatus::kInterrupted, StepStatus::kPassed));
      }
      if (step.status == StepStatus::kInterrupted) ++interrupted_steps;
      for (const MeasurementRecord& m : step.measurements) {
        stored.insert(m.id);
        last_record = std::max(last_record, m.recorded_utc);
      }
    }
    // Every committed measurement is there (at most the one in flight may be there too).
    for (const MeasurementId id : committed.measurements) EXPECT_TRUE(stored.count(id)) << id;
    EXPECT_GE(stored.size(), committed.measurements.size());
    EXPECT_LE(stored.size(), committed.measurements.size() + 1);
    EXPECT_LE(unreported_steps, 2);
    EXPECT_LE(interrupted_steps, 1);
    // The end time is the last committed record, not the time of this open.
    EXPECT_EQ(r.summary.end_utc, last_record);
  }
}

}  // namespace
}  // namespace hilt::db
