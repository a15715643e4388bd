#include "db/results_store.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/sha256.hpp"
#include "db/process_identity.hpp"
#include "db/sqlite.hpp"
#include "harness/report/record_formats.hpp"
#include "tests/db/temp_dir.hpp"
#include "tests/support/eventually.hpp"

namespace hilt::db {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using testing::sample_run_start;
using testing::TempDir;

// Strings an operator, a serial number or a reason might hold, and some an attacker might.
std::vector<std::string> hostile_strings() {
  std::string long_text;
  for (int i = 0; long_text.size() < 10 * 1024; ++i)
    long_text += "line " + std::to_string(i) + " ';\"\n";
  return {
      "O'Brien",
      "\"quoted\"",
      "a;b;c",
      "'); DROP TABLE runs;--",
      "Robert'); DELETE FROM measurements WHERE ('1'='1",
      "Gr\xc3\xbc\xc3\x9f Gott \xe2\x80\x94 \xe6\xb5\x8b\xe8\xaf\x95 \xf0\x9f\x9b\xb0",  // ü ß —
                                                                                         // 测试
                                                                                         // 🛰
      "tab\there\r\nnew line, comma",
      "%s %n {} $1 ?1 :name @x",
      long_text,
  };
}

TEST(ResultsStore, HostileStringsAreStoredAndReadBackVerbatim) {
  TempDir dir;
  ResultsStore store = ResultsStore::open(dir.file("hilt.db"));
  for (const std::string& s : hostile_strings()) {
    RunStart start;
    start.unit = store.upsert_unit({s, s});
    start.station = store.upsert_station({s, s, s});
    start.procedure = store.upsert_procedure({s, s, s, s});
    start.operator_name = s;
    start.software_version = s;
    start.git_hash = s;
    const RunId run = store.begin_run(start);
    const StepId step = store.begin_step(run, 0, s);
    store.add_measurement(
        run, step,
        {.name = s, .value = 1.5, .unit = s, .low = 1, .high = 2, .verdict = Verdict::kPass});
    store.add_artifact(run, {s, s, 12, s});
    store.finish_step(step, StepStatus::kPassed, s);
    store.finish_run(run, RunStatus::kFailed, s);

    const RunRecord r = store.run(run);
    EXPECT_EQ(r.summary.unit_serial, s);
    EXPECT_EQ(r.summary.unit_model, s);
    EXPECT_EQ(r.summary.station_name, s);
    EXPECT_EQ(r.station_description, s);
    EXPECT_EQ(r.station_config_sha256, s);
    EXPECT_EQ(r.summary.procedure_name, s);
    EXPECT_EQ(r.summary.procedure_version, s);
    EXPECT_EQ(r.procedure_sha256, s);
    EXPECT_EQ(r.summary.operator_name, s);
    EXPECT_EQ(r.software_version, s);
    EXPECT_EQ(r.git_hash, s);
    EXPECT_EQ(r.summary.reason, s);
    ASSERT_EQ(r.steps.size(), 1u);
    EXPECT_EQ(r.steps[0].name, s);
    EXPECT_EQ(r.steps[0].message, s);
    ASSERT_EQ(r.steps[0].measurements.size(), 1u);
    EXPECT_EQ(r.steps[0].measurements[0].measurement.name, s);
    EXPECT_EQ(r.steps[0].measurements[0].measurement.unit, s);
    ASSERT_EQ(r.artifacts.size(), 1u);
    EXPECT_EQ(r.artifacts[0].artifact.kind, s);
    EXPECT_EQ(r.artifacts[0].artifact.path, s);
    EXPECT_EQ(r.artifacts[0].artifact.sha256, s);
    // The serial number works as a filter value, not as SQL.
    const auto found = store.history({.unit_serial = s});
    ASSERT_EQ(found.size(), 1u);
    EXPECT_EQ(found[0].id, run);
  }
  // Every table is still there and holds one row per string.
  EXPECT_EQ(store.history().size(), hostile_strings().size());
}

TEST(ResultsStore, RunLifecycleIsRecordedWithLimitsVerdictsAndTraceability) {
  TempDir dir;
  ResultsStore store = ResultsStore::open(dir.file("hilt.db"));
  RunStart start = sample_run_start(store);
  start.start_utc = "2026-12-01T08:00:00.000Z";
  const RunId run = store.begin_run(start);
  EXPECT_EQ(store.run(run).summary.status, RunStatus::kRunning);
  EXPECT_EQ(store.run(run).summary.end_utc, "");
  EXPECT_EQ(store.run(run).pid, static_cast<std::int64_t>(getpid()));
  EXPECT_EQ(store.run(run).host, current_process().host);

  const StepId attitude = store.begin_step(run, 0, "attitude ENU", "2026-12-01T08:00:01.000Z");
  store.finish_step(attitude, StepStatus::kDone, "", "2026-12-01T08:01:00.000Z");
  const StepId estimate = store.begin_step(run, 1, "estimate", "2026-12-01T08:01:00.000Z");
  Measurement dt_ge{
      .name = "dt_ge", .value = 3.5e-4, .unit = "s", .low = -2e-3, .high = 2e-3, .std_error = 4e-6};
  dt_ge.verdict = judge(dt_ge);
  Measurement linear{.name = "linear", .value = 0, .expected = true};
  linear.verdict = judge(linear);
  Measurement frames{.name = "frames", .value = 720000, .unit = ""};
  store.add_measurement(run, estimate, dt_ge);
  store.add_measurement(run, estimate, linear);
  store.add_measurement(run, estimate, frames);
  store.finish_step(estimate, StepStatus::kFailed, "not linear", "2026-12-01T09:00:00.000Z");
  store.add_artifact(run, {"capture", "captures/run1.rins", 123456, std::string(64, 'c')});
  store.finish_run(run, RunStatus::kFailed, "limit linear failed", "2026-12-01T09:00:01.000Z");

  const RunRecord r = store.run(run);
  EXPECT_EQ(r.summary.status, RunStatus::kFailed);
  EXPECT_EQ(r.summary.reason, "limit linear failed");
  EXPECT_EQ(r.summary.start_utc, "2026-12-01T08:00:00.000Z");
  EXPECT_EQ(r.summary.end_utc, "2026-12-01T09:00:01.000Z");
  EXPECT_EQ(r.summary.pass_count, 1);
  EXPECT_EQ(r.summary.fail_count, 1);
  EXPECT_EQ(r.summary.none_count, 1);
  EXPECT_EQ(r.summary.unit_serial, "SN-0001");
  EXPECT_EQ(r.summary.unit_model, "RINS-2A");
  EXPECT_EQ(r.summary.procedure_version, "1.0");
  EXPECT_EQ(r.git_hash, "abcdef012345");
  ASSERT_EQ(r.steps.size(), 2u);
  EXPECT_EQ(r.steps[0].status, StepStatus::kDone);
  EXPECT_EQ(r.steps[1].status, StepStatus::kFailed);
  EXPECT_EQ(r.steps[1].message, "not linear");
  ASSERT_EQ(r.steps[1].measurements.size(), 3u);
  const Measurement& got = r.steps[1].measurements[0].measurement;
  EXPECT_EQ(got.value, 3.5e-4);
  EXPECT_EQ(got.low, -2e-3);
  EXPECT_EQ(got.high, 2e-3);
  EXPECT_EQ(got.std_error, 4e-6);
  EXPECT_EQ(got.verdict, Verdict::kPass);
  EXPECT_EQ(r.steps[1].measurements[1].measurement.expected, true);
  EXPECT_EQ(r.steps[1].measurements[1].measurement.verdict, Verdict::kFail);
  EXPECT_FALSE(r.steps[1].measurements[2].measurement.low.has_value());
  EXPECT_EQ(r.steps[1].measurements[2].measurement.verdict, Verdict::kNone);
  ASSERT_EQ(r.artifacts.size(), 1u);
  EXPECT_EQ(r.artifacts[0].artifact.size_bytes, 123456);
}

TEST(ResultsStore, UpsertsReturnTheSameIdForTheSameThing) {
  TempDir dir;
  ResultsStore store = ResultsStore::open(dir.file("hilt.db"));
  const UnitId unit = store.upsert_unit({"SN-1", "A"});
  EXPECT_EQ(store.upsert_unit({"SN-1", "B"}), unit);  // model updated, same unit
  EXPECT_NE(store.upsert_unit({"SN-2", "A"}), unit);
  const StationId station = store.upsert_station({"lab", "d", "sha1"});
  EXPECT_EQ(store.upsert_station({"lab", "d2", "sha1"}), station);
  EXPECT_NE(store.upsert_station({"lab", "d", "sha2"}), station);  // edited station file
  const ProcedureId procedure = store.upsert_procedure({"acc", "1", "h1", "t"});
  EXPECT_EQ(store.upsert_procedure({"acc", "1", "h1", "t"}), procedure);
  EXPECT_NE(store.upsert_procedure({"acc", "1", "h2", "t2"}), procedure);
}

TEST(ResultsStore, RefusesInconsistentWrites) {
  TempDir dir;
  ResultsStore store = ResultsStore::open(dir.file("hilt.db"));
  const RunId run_a = store.begin_run(sample_run_start(store));
  const RunId run_b = store.begin_run(sample_run_start(store));
  const StepId step_a = store.begin_step(run_a, 0, "a");
  // A measurement on another run's step.
  EXPECT_THROW(store.add_measurement(run_b, step_a, {.name = "x"}), DbError);
  // Foreign keys are on: unknown run or unit.
  EXPECT_THROW(store.begin_step(999, 0, "x"), DbError);
  RunStart bad = sample_run_start(store);
  bad.unit = 999;
  EXPECT_THROW(store.begin_run(bad), DbError);
  // The same step index twice in one run.
  EXPECT_THROW(store.begin_step(run_a, 0, "again"), DbError);
  EXPECT_THROW(store.finish_step(12345, StepStatus::kDone, ""), DbError);
  EXPECT_THROW(store.finish_run(run_a, RunStatus::kRunning, ""), DbError);
  EXPECT_THROW(store.finish_run(999, RunStatus::kPassed, ""), RunNotFound);
  try {
    store.run(999);
    FAIL() << "unknown run";
  } catch (const RunNotFound& e) {
    EXPECT_THAT(e.what(), HasSubstr("no run 999"));
  }
  EXPECT_EQ(store.run(run_a).steps.size(), 1u);
  EXPECT_EQ(store.run(run_b).summary.pass_count + store.run(run_b).summary.none_count, 0);
}

TEST(ResultsStore, NanValuesRoundTripAsNan) {
  TempDir dir;
  ResultsStore store = ResultsStore::open(dir.file("hilt.db"));
  const RunId run = store.begin_run(sample_run_start(store));
  const StepId step = store.begin_step(run, 0, "s");
  Measurement m{.name = "dt_ga", .value = std::nan(""), .unit = "s", .high = 2e-3};
  m.verdict = judge(m);
  EXPECT_EQ(m.verdict, Verdict::kFail);
  store.add_measurement(run, step, m);
  const Measurement got = store.run(run).steps[0].measurements[0].measurement;
  EXPECT_TRUE(std::isnan(got.value));
  EXPECT_EQ(got.verdict, Verdict::kFail);
}

TEST(ResultsStore, HistoryIsNewestFirstAndFilters) {
  TempDir dir;
  ResultsStore store = ResultsStore::open(dir.file("hilt.db"));
  auto add = [&](const std::string& serial, const std::string& start_utc, RunStatus status) {
    RunStart start = sample_run_start(store, serial);
    start.start_utc = start_utc;
    const RunId run = store.begin_run(start);
    store.finish_run(run, status, "");
    return run;
  };
  const RunId a = add("SN-1", "2026-11-30T23:59:59.999Z", RunStatus::kPassed);
  const RunId b = add("SN-2", "2026-12-01T00:00:00.000Z", RunStatus::kFailed);
  const RunId c = add("SN-1", "2026-12-05T10:00:00.000Z", RunStatus::kFailed);
  const RunId d = add("SN-1", "2026-12-05T10:00:00.000Z", RunStatus::kPassed);  // same time: id
  auto ids = [](const std::vector<RunSummary>& runs) {
    std::vector<RunId> out;
    for (const auto& r : runs) out.push_back(r.id);
    return out;
  };
  EXPECT_THAT(ids(store.history()), ElementsAre(d, c, b, a));
  EXPECT_THAT(ids(store.history({.unit_serial = "SN-1"})), ElementsAre(d, c, a));
  EXPECT_THAT(ids(store.history({.status = RunStatus::kFailed})), ElementsAre(c, b));
  EXPECT_THAT(ids(store.history({.since_utc = "2026-12-01"})), ElementsAre(d, c, b));
  EXPECT_THAT(ids(store.history({.since_utc = "2026-12-05T10:00"})), ElementsAre(d, c));
  EXPECT_THAT(
      ids(store.history(
          {.unit_serial = "SN-1", .status = RunStatus::kPassed, .since_utc = "2026-12-01"})),
      ElementsAre(d));
  EXPECT_THAT(ids(store.history({.limit = 2})), ElementsAre(d, c));
  EXPECT_TRUE(store.history({.unit_serial = "SN-9"}).empty());
}

TEST(ResultsStore, ExportIsOneRowPerMeasurementInRunStepOrder) {
  TempDir dir;
  ResultsStore store = ResultsStore::open(dir.file("hilt.db"));
  RunStart start = sample_run_start(store);
  start.start_utc = "2026-12-02T00:00:00.000Z";
  const RunId late = store.begin_run(start);
  start.start_utc = "2026-12-01T00:00:00.000Z";
  const RunId early = store.begin_run(start);
  for (const RunId run : {late, early}) {
    const StepId s1 = store.begin_step(run, 1, "second");
    const StepId s0 = store.begin_step(run, 0, "first");
    store.add_measurement(run, s1, {.name = "b", .value = 2});
    store.add_measurement(run, s0, {.name = "a", .value = 1});
  }
  std::vector<std::string> rows;
  store.export_rows({}, [&](const ExportRow& r) {
    rows.push_back(std::to_string(r.run) + "/" + r.step_name + "/" + r.measurement.name);
    EXPECT_EQ(r.unit_serial, "SN-0001");
    EXPECT_EQ(r.station_name, "lab-1");
  });
  const std::string e = std::to_string(early);
  const std::string l = std::to_string(late);
  EXPECT_THAT(rows, ElementsAre(e + "/first/a", e + "/second/b", l + "/first/a", l + "/second/b"));
  rows.clear();
  store.export_rows({.since_utc = "2026-12-02"},
                    [&](const ExportRow& r) { rows.push_back(r.measurement.name); });
  EXPECT_THAT(rows, ElementsAre("a", "b"));
}

// A pid that existed and is gone: a child that exited and was reaped.
std::int64_t dead_pid() {
  const pid_t child = fork();
  if (child == 0) _exit(0);
  waitpid(child, nullptr, 0);
  return child;
}

TEST(ResultsStore, RunsOfDeadWritersBecomeInterruptedAtTheLastCommittedRecord) {
  TempDir dir;
  const auto path = dir.file("hilt.db");
  RunId dead_run = 0;
  RunId live_run = 0;
  RunId other_host_run = 0;
  {
    ResultsStore store = ResultsStore::open(path);
    RunStart start = sample_run_start(store);
    start.start_utc = "2026-12-01T08:00:00.000Z";
    dead_run = store.begin_run(start);
    const StepId s0 = store.begin_step(dead_run, 0, "attitude", "2026-12-01T08:00:01.000Z");
    store.add_measurement(dead_run, s0, {.name = "attitude_ok", .verdict = Verdict::kPass});
    store.finish_step(s0, StepStatus::kDone, "", "2026-12-01T08:02:00.000Z");
    store.begin_step(dead_run, 1, "rotation 6 dps", "2026-12-01T08:03:00.000Z");
    live_run = store.begin_run(sample_run_start(store));
    other_host_run = store.begin_run(sample_run_start(store));
  }
  {
    // Pretend the first run's writer was another process that is gone by now, and the third was
    // written on another host (which cannot be checked from here).
    sqlite::Database db(path, SQLITE_OPEN_READWRITE);
    sqlite::Statement(db, "UPDATE runs SET pid = ?, writer_token = '' WHERE id = ?")
        .bind(1, dead_pid())
        .bind(2, dead_run)
        .run();
    db.exec("UPDATE measurements SET recorded_utc = '2026-12-01T08:01:00.000Z'");
    sqlite::Statement(db, "UPDATE runs SET host = 'another-host' WHERE id = ?")
        .bind(1, other_host_run)
        .run();
  }
  ResultsStore store = ResultsStore::open(path);
  EXPECT_THAT(store.open_report().interrupted_runs, ElementsAre(dead_run));
  const RunRecord r = store.run(dead_run);
  EXPECT_EQ(r.summary.status, RunStatus::kInterrupted);
  EXPECT_EQ(r.summary.end_utc, "2026-12-01T08:03:00.000Z");  // start of the unfinished step
  EXPECT_EQ(r.summary.pass_count, 1);
  {
    sqlite::Database db(path, SQLITE_OPEN_READONLY);  // settled in the row, not only counted live
    sqlite::Statement q(db, "SELECT pass_count FROM runs WHERE id = ?");
    q.bind(1, dead_run);
    ASSERT_TRUE(q.step());
    EXPECT_EQ(q.get_int(0), 1);
  }
  EXPECT_THAT(r.summary.reason, HasSubstr("writer process"));
  EXPECT_THAT(r.summary.reason, HasSubstr("rotation 6 dps"));
  ASSERT_EQ(r.steps.size(), 2u);
  EXPECT_EQ(r.steps[0].status, StepStatus::kDone);
  EXPECT_EQ(r.steps[1].status, StepStatus::kInterrupted);
  EXPECT_EQ(store.run(live_run).summary.status, RunStatus::kRunning);  // this process: alive
  EXPECT_EQ(store.run(other_host_run).summary.status, RunStatus::kRunning);
  // A second open has nothing more to do.
  EXPECT_TRUE(ResultsStore::open(path).open_report().interrupted_runs.empty());
}

TEST(ResultsStore, ArtifactBegunAtOpenIsCompletedOrLeftIncompleteWithWhatIsOnDisk) {
  TempDir dir;
  const auto path = dir.file("hilt.db");
  const auto capture = dir.file("capture.rins");
  RunId dead_run = 0;
  {
    ResultsStore store = ResultsStore::open(path);
    // A run whose capture completes.
    const RunId run = store.begin_run(sample_run_start(store));
    const ArtifactId a = store.begin_artifact(run, "capture", "done.rins");
    RunRecord r = store.run(run);
    ASSERT_EQ(r.artifacts.size(), 1u);
    EXPECT_FALSE(r.artifacts[0].artifact.complete);
    EXPECT_EQ(r.artifacts[0].artifact.size_bytes, 0);
    store.finish_artifact(a, 4096, std::string(64, 'f'));
    r = store.run(run);
    EXPECT_TRUE(r.artifacts[0].artifact.complete);
    EXPECT_EQ(r.artifacts[0].artifact.size_bytes, 4096);
    EXPECT_EQ(r.artifacts[0].artifact.sha256, std::string(64, 'f'));
    EXPECT_THROW(store.finish_artifact(a + 100, 1, "x"), DbError);
    // A run whose writer dies while its capture is open.
    dead_run = store.begin_run(sample_run_start(store));
    store.begin_artifact(dead_run, "capture", capture.string());
    store.begin_artifact(dead_run, "capture-verify", dir.file("never-written.rins").string());
  }
  { std::ofstream(capture, std::ios::binary) << std::string(1000, 'x'); }
  {
    sqlite::Database db(path, SQLITE_OPEN_READWRITE);
    sqlite::Statement(db, "UPDATE runs SET pid = ?, writer_token = '' WHERE id = ?")
        .bind(1, dead_pid())
        .bind(2, dead_run)
        .run();
  }
  ResultsStore store = ResultsStore::open(path);
  ASSERT_THAT(store.open_report().interrupted_runs, ElementsAre(dead_run));
  const RunRecord r = store.run(dead_run);
  ASSERT_EQ(r.artifacts.size(), 2u);
  EXPECT_FALSE(r.artifacts[0].artifact.complete);
  EXPECT_EQ(r.artifacts[0].artifact.size_bytes, 1000);
  EXPECT_EQ(r.artifacts[0].artifact.sha256, sha256_hex(std::string(1000, 'x')));
  EXPECT_FALSE(r.artifacts[1].artifact.complete);  // no file: nothing to measure
  EXPECT_EQ(r.artifacts[1].artifact.size_bytes, 0);
  EXPECT_EQ(r.artifacts[1].artifact.sha256, "");
  std::ostringstream text;
  report::write_run_text(text, r);
  EXPECT_THAT(text.str(), HasSubstr("incomplete"));
}

TEST(ProcessIdentity, TellsLiveReusedAndDeadProcessesApart) {
  const ProcessIdentity self = current_process();
  EXPECT_TRUE(is_alive(self));
  EXPECT_FALSE(self.start_token.empty());
  ProcessIdentity reused = self;
  reused.start_token += "0";  // same pid, different start: the pid was reused
  EXPECT_FALSE(is_alive(reused));
  ProcessIdentity dead = self;
  dead.pid = dead_pid();
  EXPECT_FALSE(is_alive(dead));
  // A zombie (exited, not yet reaped) is gone too.
  const pid_t child = fork();
  if (child == 0) _exit(0);
  ProcessIdentity zombie{self.host, child, ""};
  EXPECT_TRUE(
      hilt::testing::eventually([&] { return !is_alive(zombie); }, std::chrono::seconds(1)));
  waitpid(child, nullptr, 0);
  ProcessIdentity remote = dead;
  remote.host = "another-host";
  EXPECT_TRUE(is_alive(remote));
}

TEST(NormalizeUtc, AcceptsDatesAndTimesRejectsTheRest) {
  EXPECT_EQ(normalize_utc("2026-12-01"), "2026-12-01");
  EXPECT_EQ(normalize_utc("2026-12-01T08:30"), "2026-12-01T08:30");
  EXPECT_EQ(normalize_utc("2026-12-01 08:30:15Z"), "2026-12-01T08:30:15");
  EXPECT_EQ(normalize_utc("2026-12-01T08:30:15.250Z"), "2026-12-01T08:30:15.250");
  for (const char* bad : {"", "yesterday", "2026-13-01", "2026-12-1", "2026-12-01T8:30",
                          "2026-12-01T08:30:15.", "2026-12-01'; DROP TABLE runs;--"}) {
    EXPECT_THROW(normalize_utc(bad), hilt::InputError) << bad;
  }
  const std::string now = utc_now();
  EXPECT_EQ(now.size(), 24u);
  EXPECT_EQ(normalize_utc(now) + "Z", now);
}

}  // namespace
}  // namespace hilt::db
