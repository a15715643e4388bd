// `hilt report` as a user runs it: the real executable, a real database file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "db/results_store.hpp"
#include "harness/report/report.hpp"

namespace hilt::harness {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct Result {
  int exit_code = -1;
  std::string out;
  std::string err;
};

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Result run_hilt(const std::string& args, const fs::path& dir) {
  const fs::path hilt = fs::path(HILT_BINARY_DIR) / "harness" / "hilt";
  const std::string command = "cd '" + dir.string() + "' && '" + hilt.string() + "' " + args +
                              " >'" + (dir / "stdout").string() + "' 2>'" +
                              (dir / "stderr").string() + "'";
  const int status = std::system(command.c_str());
  Result r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_file(dir / "stdout");
  r.err = read_file(dir / "stderr");
  return r;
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
}  // namespace hilt::harness
