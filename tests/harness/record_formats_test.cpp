#include "harness/report/record_formats.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "db/results_store.hpp"
#include "tests/db/temp_dir.hpp"

namespace hilt::report {
using namespace hilt::db;
namespace {

using hilt::testing::TempDir;
using ::testing::HasSubstr;

// RFC 4180 reader for the test: returns records of fields.
std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> records(1);
  std::string field;
  bool quoted = false;
  bool field_started = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"' && !field_started) {
      quoted = true;
      field_started = true;
    } else if (c == ',') {
      records.back().push_back(field);
      field.clear();
      field_started = false;
    } else if (c == '\n') {
      records.back().push_back(field);
      field.clear();
      field_started = false;
      records.emplace_back();
    } else {
      field += c;
      field_started = true;
    }
  }
  if (records.back().empty()) records.pop_back();
  return records;
}

TEST(CsvField, QuotesOnlyWhatNeedsQuoting) {
  EXPECT_EQ(csv_field("plain"), "plain");
  EXPECT_EQ(csv_field(""), "");
  EXPECT_EQ(csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(csv_field("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(csv_field("cr\r"), "\"cr\r\"");
}

TEST(EscapeControl, KeepsOneRunOnOneLine) {
  EXPECT_EQ(escape_control("a\nb\tc\x1b[31m"), "a\\x0ab\\x09c\\x1b[31m");
  EXPECT_EQ(escape_control("Gr\xc3\xbc\xc3\x9f"), "Gr\xc3\xbc\xc3\x9f");  // UTF-8 untouched
}

class ExportFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    store_ = std::make_unique<ResultsStore>(ResultsStore::open(dir_.file("hilt.db")));
    RunStart start = db::testing::sample_run_start(*store_, kSerial);
    start.start_utc = "2026-12-01T08:00:00.000Z";
    run_ = store_->begin_run(start);
    const StepId step = store_->begin_step(run_, 3, kStep);
    store_->add_measurement(run_, step,
                            {.name = "dt_ge",
                             .value = 3.5e-4,
                             .unit = "s",
                             .low = -2e-3,
                             .high = 2e-3,
                             .std_error = 4e-6,
                             .verdict = Verdict::kPass});
    store_->add_measurement(
        run_, step, {.name = "linear", .value = 1, .expected = true, .verdict = Verdict::kPass});
    store_->finish_run(run_, RunStatus::kPassed, "");
  }
  static constexpr const char* kSerial = "SN,\"7\"\nx";
  static constexpr const char* kStep = "rotation; 6 \xc2\xb0/s, 'flip'";
  TempDir dir_;
  std::unique_ptr<ResultsStore> store_;
  RunId run_ = 0;
};

TEST_F(ExportFixture, CsvReadsBackFieldForField) {
  std::ostringstream out;
  EXPECT_EQ(write_export(out, ExportFormat::csv, *store_, {}), 2u);
  const auto records = parse_csv(out.str());
  ASSERT_EQ(records.size(), 3u);
  const std::vector<std::string> header = {
      "run_id",        "unit",          "station",      "procedure",     "procedure_version",
      "run_start_utc", "run_status",    "step_index",   "step",          "measurement",
      "value",         "unit_of_value", "low",          "high",          "expected",
      "std_error",     "verdict",       "marginal_low", "marginal_high", "batch",
      "socket"};
  EXPECT_EQ(records[0], header);
  const std::vector<std::string> first = {std::to_string(run_),
                                          kSerial,
                                          "lab-1",
                                          "acceptance",
                                          "1.0",
                                          "2026-12-01T08:00:00.000Z",
                                          "passed",
                                          "3",
                                          kStep,
                                          "dt_ge",
                                          "0.00035",
                                          "s",
                                          "-0.002",
                                          "0.002",
                                          "",
                                          "4e-06",
                                          "pass",
                                          "",
                                          "",
                                          "",   // no batch:
                                          ""};  // a run on its own
  EXPECT_EQ(records[1], first);
  EXPECT_EQ(records[2][9], "linear");
  EXPECT_EQ(records[2][14], "true");
  EXPECT_EQ(records[2][12], "");  // no numeric limit: empty cell
}

TEST_F(ExportFixture, JsonReadsBackAndSinceFilters) {
  std::ostringstream out;
  write_export(out, ExportFormat::json, *store_, {});
  const auto rows = nlohmann::json::parse(out.str());
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0]["unit"], kSerial);
  EXPECT_EQ(rows[0]["unit_of_value"], "s");
  EXPECT_EQ(rows[0]["step"], kStep);
  EXPECT_EQ(rows[0]["value"].get<double>(), 3.5e-4);
  EXPECT_EQ(rows[0]["low"].get<double>(), -2e-3);
  EXPECT_TRUE(rows[0]["expected"].is_null());
  EXPECT_EQ(rows[1]["expected"], true);
  std::ostringstream none;
  EXPECT_EQ(write_export(none, ExportFormat::json, *store_, {.since_utc = "2026-12-02"}), 0u);
  EXPECT_TRUE(nlohmann::json::parse(none.str()).empty());
}

TEST_F(ExportFixture, HistoryAndShowRenderTextAndJson) {
  std::ostringstream text;
  write_history_text(text, store_->history());
  // Header plus exactly one line for the run, even with a newline in the serial number.
  const std::string lines = text.str();
  EXPECT_EQ(std::count(lines.begin(), lines.end(), '\n'), 2);
  EXPECT_THAT(lines, HasSubstr("SN,\"7\"\\x0ax"));
  EXPECT_THAT(lines, HasSubstr("passed"));
  std::ostringstream json_out;
  write_history_json(json_out, store_->history());
  const auto history = nlohmann::json::parse(json_out.str());
  ASSERT_EQ(history.size(), 1u);
  EXPECT_EQ(history[0]["unit"], kSerial);
  EXPECT_EQ(history[0]["verdicts"]["pass"], 2);

  std::ostringstream show;
  write_run_text(show, store_->run(run_));
  EXPECT_THAT(show.str(), HasSubstr("dt_ge"));
  EXPECT_THAT(show.str(), HasSubstr("|x| <= 0.002"));
  EXPECT_THAT(show.str(), HasSubstr("= true"));
  std::ostringstream show_json;
  write_run_json(show_json, store_->run(run_));
  const auto run = nlohmann::json::parse(show_json.str());
  EXPECT_EQ(run["id"], run_);
  ASSERT_EQ(run["steps"].size(), 1u);
  EXPECT_EQ(run["steps"][0]["measurements"][0]["std_error"].get<double>(), 4e-6);
  EXPECT_EQ(run["steps"][0]["measurements"][1]["verdict"], "pass");
}

// A value that could not be computed reads "NaN" where people read it and is an empty cell
// (NULL) where programs do.
TEST(Formats, NotComputedValueIsNaNInShowAndEmptyInCsv) {
  TempDir dir;
  ResultsStore store = ResultsStore::open(dir.file("hilt.db"));
  const RunId run = store.begin_run(db::testing::sample_run_start(store, "SN-1"));
  const StepId step = store.begin_step(run, 0, "estimate");
  store.add_measurement(run, step,
                        {.name = "dt_ga_s",
                         .value = std::nan(""),
                         .unit = "s",
                         .high = 2e-3,
                         .verdict = Verdict::kFail});
  std::ostringstream show;
  write_run_text(show, store.run(run));
  EXPECT_THAT(show.str(), HasSubstr("NaN s"));
  EXPECT_THAT(show.str(), HasSubstr("<= 0.002"));
  std::ostringstream csv;
  write_export(csv, ExportFormat::csv, store, {});
  const auto records = parse_csv(csv.str());
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(records[1][9], "dt_ga_s");
  EXPECT_EQ(records[1][10], "");
  EXPECT_EQ(records[1][13], "0.002");
}

}  // namespace
}  // namespace hilt::report
