// The database commands of the hilt executable, run as a user would: exit codes and output.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/sha256.hpp"
#include "db/results_store.hpp"
#include "db/schema.hpp"
#include "tests/db/temp_dir.hpp"
#include "tests/support/child_process.hpp"

namespace hilt::db {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

using Result = hilt::testing::ProgramResult;

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    ResultsStore store = ResultsStore::open(db_);
    RunStart start = testing::sample_run_start(store, "SN-42");
    start.start_utc = "2026-12-01T08:00:00.000Z";
    run_ = store.begin_run(start);
    const StepId step = store.begin_step(run_, 0, "estimate");
    store.add_measurement(run_, step,
                          {.name = "dt_ge",
                           .value = 3.5e-4,
                           .unit = "s",
                           .low = -2e-3,
                           .high = 2e-3,
                           .verdict = Verdict::kPass});
    store.finish_step(step, StepStatus::kPassed, "");
    store.finish_run(run_, RunStatus::kPassed, "");
  }

  // Runs `hilt ARGS` through the shell with the given environment prefix; arguments are passed
  // unquoted.
  Result hilt(const std::string& args, const std::string& env = "") {
    const std::string command = env + " '" + std::string(kHilt) + "' " + args;
    return hilt::testing::run_program({"/bin/sh", "-c", command});
  }
  std::string db_arg() const { return "--db '" + db_.string() + "'"; }

  static constexpr const char* kHilt = HILT_EXE;
  TempDir dir_;
  std::filesystem::path db_ = dir_.file("hilt.db");
  RunId run_ = 0;
};

TEST_F(Cli, HistoryListsRunsAndFilters) {
  const Result text = hilt("history " + db_arg());
  EXPECT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("SN-42"));
  EXPECT_THAT(text.out, HasSubstr("2026-12-01T08:00:00.000Z"));
  const Result json =
      hilt("history --json --unit SN-42 --status passed --since 2026-12-01 " + db_arg());
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const auto runs = nlohmann::json::parse(json.out);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0]["id"], run_);
  EXPECT_EQ(runs[0]["verdicts"]["pass"], 1);
  EXPECT_TRUE(nlohmann::json::parse(hilt("history --json --unit SN-43 " + db_arg()).out).empty());
  const Result bad_status = hilt("history --status PASS " + db_arg());
  EXPECT_EQ(bad_status.exit_code, 2);
  EXPECT_THAT(bad_status.err, HasSubstr("unknown run status 'PASS'"));
  const Result bad_date = hilt("history --since yesterday " + db_arg());
  EXPECT_EQ(bad_date.exit_code, 2);
  EXPECT_THAT(bad_date.err, HasSubstr("invalid date 'yesterday'"));
}

TEST_F(Cli, ShowPrintsARunAndRejectsUnknownRuns) {
  const Result text = hilt("show " + std::to_string(run_) + " " + db_arg());
  EXPECT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("dt_ge"));
  EXPECT_THAT(text.out, HasSubstr("pass"));
  const Result json = hilt("show --json " + std::to_string(run_) + " " + db_arg());
  ASSERT_EQ(json.exit_code, 0);
  EXPECT_EQ(nlohmann::json::parse(json.out)["steps"][0]["measurements"][0]["high"], 2e-3);
  const Result unknown = hilt("show 999 " + db_arg());
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_THAT(unknown.err, HasSubstr("no run 999"));
}

TEST_F(Cli, ExportNeedsAFormatAndWritesCsv) {
  const Result csv = hilt("export --csv " + db_arg());
  ASSERT_EQ(csv.exit_code, 0) << csv.err;
  EXPECT_THAT(csv.out, HasSubstr("run_id,unit,station"));
  EXPECT_THAT(csv.out, HasSubstr(",dt_ge,0.00035,s,-0.002,0.002,,,pass,,,,\n"));
  EXPECT_EQ(nlohmann::json::parse(hilt("export --json " + db_arg()).out).size(), 1u);
  EXPECT_EQ(hilt("export " + db_arg()).exit_code, 2);
  EXPECT_EQ(hilt("export --csv --json " + db_arg()).exit_code, 2);
}

TEST_F(Cli, DbCheckMigrateAndPath) {
  const Result ok = hilt("db check " + db_arg());
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_THAT(ok.out, HasSubstr(": ok (schema version " + std::to_string(schema_version()) + ")"));

  const auto garbage = dir_.file("garbage.db");
  std::ofstream(garbage, std::ios::binary) << std::string(5000, '\x17');
  const std::string sha = sha256_file_hex(garbage);
  const Result bad = hilt("db check --db '" + garbage.string() + "'");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.out, HasSubstr("NOT OK"));
  const Result history = hilt("history --db '" + garbage.string() + "'");
  EXPECT_EQ(history.exit_code, 2);
  EXPECT_THAT(history.err, HasSubstr(garbage.string()));
  EXPECT_EQ(sha256_file_hex(garbage), sha);

  const auto old = dir_.file("old.db");
  {
    sqlite::Database db(old, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    migrate_to(db, 1);
  }
  const Result migrate = hilt("db migrate --db '" + old.string() + "'");
  EXPECT_EQ(migrate.exit_code, 0) << migrate.err;
  EXPECT_THAT(migrate.out,
              HasSubstr("migrated from schema version 1 to " + std::to_string(schema_version())));
  EXPECT_TRUE(std::filesystem::exists(old.string() + ".v1.bak"));
  EXPECT_THAT(hilt("db migrate --db '" + old.string() + "'").out, HasSubstr("already at"));

  EXPECT_EQ(hilt("db path", "HILT_DB=/tmp/elsewhere.db").out, "/tmp/elsewhere.db\n");
  EXPECT_EQ(hilt("db path --db /tmp/flag.db", "HILT_DB=/tmp/elsewhere.db").out, "/tmp/flag.db\n");
  const Result missing = hilt("history --db '" + dir_.file("none.db").string() + "'");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.err, HasSubstr("no such file"));
  EXPECT_FALSE(std::filesystem::exists(dir_.file("none.db")));
}

}  // namespace
}  // namespace hilt::db
