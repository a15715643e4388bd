// `hilt report` as a user runs it: the real executable, a real database file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "db/results_store.hpp"
#include "harness/report/report.hpp"
#include "tests/support/child_process.hpp"

namespace hilt::report {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using ::testing::HasSubstr;

using Result = hilt::testing::ProgramResult;

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// `hilt ARGS` through the shell, in `dir`; arguments are passed unquoted.
Result run_hilt(const std::string& args, const fs::path& dir) {
  return hilt::testing::run_program({"/bin/sh", "-c", "'" HILT_EXE "' " + args}, 120s,
                                    {.cwd = dir});
}

fs::path test_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::path(HILT_BINARY_DIR) / "test-output" / "cmd_report_test" / info->name();
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

db::RunId make_run(const fs::path& db_path) {
  db::ResultsStore store = db::ResultsStore::open(db_path);
  const db::RunId run = store.begin_run(
      {store.upsert_unit({"SN-7", "RINS"}), store.upsert_station({"bench", "", ""}),
       store.upsert_procedure({"acceptance", "1", "", ""}), "op", "0.1.0", "abc", ""});
  store.finish_run(run, RunStatus::kPassed, "");
  return run;
}

TEST(HiltReport, WritesTheReportAndPrintsItsPath) {
  const fs::path dir = test_dir();
  const db::RunId run = make_run(dir / "results.db");
  const Result r =
      run_hilt("report " + std::to_string(run) + " --db results.db --out reports", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path expected = dir / "reports" / report_file_name(run);
  EXPECT_EQ(fs::path(r.out.substr(0, r.out.find('\n'))), fs::absolute(expected).lexically_normal());
  ASSERT_TRUE(fs::exists(expected));
  EXPECT_THAT(read_file(expected), HasSubstr("banner passed"));
}

TEST(HiltReport, DefaultsToTheCurrentDirectoryWithoutCaptures) {
  const fs::path dir = test_dir();
  const db::RunId run = make_run(dir / "hilt.db");
  const Result r = run_hilt("report " + std::to_string(run), dir);  // ./hilt.db
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / report_file_name(run)));
}

TEST(HiltReport, UnknownRunIsAClearErrorWithExitCode2) {
  const fs::path dir = test_dir();
  make_run(dir / "hilt.db");
  const Result r = run_hilt("report 999 --db hilt.db", dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("hilt report: error: no run 999 in"));
  EXPECT_THAT(r.err, HasSubstr("hilt.db"));
  EXPECT_FALSE(fs::exists(dir / report_file_name(999)));
}

TEST(HiltReport, MissingDatabaseIsAnErrorAndIsNotCreated) {
  const fs::path dir = test_dir();
  const Result r = run_hilt("report 1 --db nowhere.db", dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("nowhere.db"));
  EXPECT_FALSE(fs::exists(dir / "nowhere.db"));
}

TEST(HiltReport, BadRunIdIsAUsageError) {
  const fs::path dir = test_dir();
  EXPECT_EQ(run_hilt("report abc", dir).exit_code, 2);
  EXPECT_EQ(run_hilt("report 0", dir).exit_code, 2);
  EXPECT_EQ(run_hilt("report", dir).exit_code, 2);
}

}  // namespace
}  // namespace hilt::report
