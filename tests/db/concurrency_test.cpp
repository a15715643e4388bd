// Readers (a second connection, the sqlite3 shell) and a second writer during a run never break
// the writer: WAL lets readers see the last commit while the writer goes on, and the busy timeout
// makes writers take turns instead of failing.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <thread>

#include "db/results_store.hpp"
#include "db/sqlite.hpp"
#include "tests/db/temp_dir.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/eventually.hpp"

namespace hilt::db {
namespace {

using testing::TempDir;

constexpr int kMeasurements = 3000;

std::int64_t count_measurements(sqlite::Database& db) {
  sqlite::Statement q(db, "SELECT COUNT(*) FROM measurements");
  q.step();
  return q.get_int64(0);
}

TEST(Concurrency, ReadersDuringWritesNeverBreakTheWriter) {
  TempDir dir;
  const auto path = dir.file("hilt.db");
  ResultsStore writer = ResultsStore::open(path);
  const RunId run = writer.begin_run(testing::sample_run_start(writer));
  const StepId step = writer.begin_step(run, 0, "capture");

  std::atomic<bool> done{false};
  std::atomic<int> reader_queries{0};
  std::atomic<int> reader_errors{0};
  std::atomic<bool> counts_monotonic{true};
  // Reader 1: a second store, as `hilt show` would open it, querying all the time.
  std::thread store_reader([&] {
    try {
      ResultsStore reader = open_existing(path);
      std::size_t last = 0;
      while (!done) {
        const RunRecord r = reader.run(run);
        const std::size_t n = r.steps.at(0).measurements.size();
        if (n < last) counts_monotonic = false;
        last = n;
        reader.history();
        ++reader_queries;
      }
    } catch (const std::exception&) {
      ++reader_errors;
    }
  });
  // Reader 2: a connection that holds one read transaction open for a long time (a slow report).
  std::atomic<std::int64_t> snapshot_before = -1;
  std::atomic<std::int64_t> snapshot_after = -1;
  std::thread slow_reader([&] {
    try {
      sqlite::Database db(path, SQLITE_OPEN_READONLY);
      db.exec("BEGIN");
      snapshot_before = count_measurements(db);
      EXPECT_TRUE(hilt::testing::eventually([&] { return done.load(); }, std::chrono::minutes(2)));
      snapshot_after = count_measurements(db);  // same snapshot: isolation holds
      db.exec("COMMIT");
    } catch (const std::exception&) {
      ++reader_errors;
    }
  });
  // Reader 3: the sqlite3 shell, as an engineer would use it during a run.
  std::atomic<int> shell_runs{0};
  std::atomic<int> shell_failures{0};
  std::thread shell_reader([&] {
    while (!done) {
      const auto shell = hilt::testing::run_program(
          {"sqlite3", "-readonly", path.string(), "SELECT COUNT(*) FROM measurements"});
      if (shell.exit_code != 0) ++shell_failures;
      ++shell_runs;
    }
  });

  int written = 0;
  for (int i = 0; i < kMeasurements; ++i) {
    writer.add_measurement(run, step, {.name = "m" + std::to_string(i), .value = i * 0.5});
    ++written;
  }
  writer.finish_step(step, StepStatus::kDone, "");
  writer.finish_run(run, RunStatus::kPassed, "");
  done = true;
  store_reader.join();
  slow_reader.join();
  shell_reader.join();

  EXPECT_EQ(written, kMeasurements);
  EXPECT_EQ(reader_errors, 0);
  EXPECT_EQ(shell_failures, 0);
  EXPECT_GT(reader_queries, 0);
  EXPECT_GT(shell_runs, 0);
  EXPECT_TRUE(counts_monotonic);
  EXPECT_EQ(snapshot_before, snapshot_after);
  EXPECT_EQ(writer.run(run).steps[0].measurements.size(), static_cast<std::size_t>(kMeasurements));
  EXPECT_EQ(check_database(path).ok, true);
}

TEST(Concurrency, TwoWritersTakeTurnsThroughTheBusyTimeout) {
  TempDir dir;
  const auto path = dir.file("hilt.db");
  { ResultsStore init = ResultsStore::open(path); }
  constexpr int kPerWriter = 1000;
  std::atomic<int> errors{0};
  auto write_run = [&](const std::string& serial) {
    try {
      ResultsStore store = ResultsStore::open(path);
      const RunId run = store.begin_run(testing::sample_run_start(store, serial));
      const StepId step = store.begin_step(run, 0, "capture");
      for (int i = 0; i < kPerWriter; ++i) store.add_measurement(run, step, {.name = "m"});
      store.finish_run(run, RunStatus::kPassed, "");
    } catch (const std::exception& e) {
      std::fprintf(stderr, "writer %s: %s\n", serial.c_str(), e.what());
      ++errors;
    }
  };
  std::thread a(write_run, "SN-A");
  std::thread b(write_run, "SN-B");
  a.join();
  b.join();
  EXPECT_EQ(errors, 0);
  ResultsStore store = open_existing(path);
  const auto runs = store.history();
  ASSERT_EQ(runs.size(), 2u);
  for (const RunSummary& r : runs) {
    EXPECT_EQ(r.none_count, kPerWriter) << r.unit_serial;
    EXPECT_EQ(r.status, RunStatus::kPassed);
  }
}

}  // namespace
}  // namespace hilt::db
