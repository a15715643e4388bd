#include "db/schema.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <set>

#include "core/sha256.hpp"
#include "db/results_store.hpp"
#include "db/uuid.hpp"
#include "tests/db/temp_dir.hpp"

namespace hilt::db {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

constexpr int kOpenRw = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;

std::set<std::string> columns_of(sqlite::Database& db, const std::string& table) {
  std::set<std::string> names;
  sqlite::Statement q(db, "SELECT name FROM pragma_table_info(?)");
  q.bind(1, table);
  while (q.step()) names.insert(q.get_text(0));
  return names;
}

std::int64_t scalar(sqlite::Database& db, const std::string& sql) {
  sqlite::Statement q(db, sql);
  q.step();
  return q.get_int64(0);
}

// A version-1 database with one finished run, written with version-1 SQL only.
void write_version1_file(const std::filesystem::path& path) {
  sqlite::Database db(path, kOpenRw);
  migrate_to(db, 1);
  db.exec(R"sql(
    INSERT INTO units (id, serial_number, model) VALUES (1, 'SN-OLD', 'RINS-1');
    INSERT INTO stations (id, name, description, config_sha256) VALUES (1, 'lab-0', 'old', 'c0');
    INSERT INTO procedures (id, name, version, sha256, text) VALUES (1, 'acceptance', '0.9', 'p0', 'x');
    INSERT INTO runs (id, unit_id, station_id, procedure_id, operator, start_utc, end_utc, status)
      VALUES (7, 1, 1, 1, 'ann', '2026-01-02T03:04:05.000Z', '2026-01-02T04:00:00.000Z', 'passed');
    INSERT INTO steps (id, run_id, idx, name, start_utc, end_utc, status)
      VALUES (1, 7, 0, 'estimate', '2026-01-02T03:04:05.000Z', '2026-01-02T03:50:00.000Z', 'passed');
    INSERT INTO measurements (run_id, step_id, name, value, unit, low_limit, high_limit, verdict,
                              recorded_utc)
      VALUES (7, 1, 'dt_ge', 3.5e-4, 's', -2e-3, 2e-3, 'pass', '2026-01-02T03:50:00.000Z');
  )sql");
}

TEST(Schema, NewFileGetsEveryTableAndColumnOfTheCurrentVersion) {
  TempDir dir;
  const auto path = dir.file("hilt.db");
  {
    ResultsStore store = ResultsStore::open(path);
    EXPECT_EQ(store.open_report().version_found, 0);
    EXPECT_EQ(store.open_report().version_now, schema_version());
    EXPECT_FALSE(store.open_report().backup.has_value());  // nothing to back up
  }
  sqlite::Database db(path, SQLITE_OPEN_READWRITE);
  EXPECT_EQ(read_user_version(db), 6);
  EXPECT_EQ(schema_version(), 6);
  sqlite::Statement mode(db, "PRAGMA journal_mode");
  mode.step();
  EXPECT_EQ(mode.get_text(0), "wal");  // persistent in the file
  const std::map<std::string, std::set<std::string>> expected = {
      {"stations", {"id", "name", "description", "config_sha256"}},
      {"units", {"id", "serial_number", "model"}},
      {"procedures", {"id", "name", "version", "sha256", "text"}},
      {"runs",
       {"id",
        "unit_id",
        "station_id",
        "procedure_id",
        "operator",
        "software_version",
        "git_hash",
        "host",
        "pid",
        "writer_token",
        "start_utc",
        "end_utc",
        "status",
        "reason",
        "pass_count",
        "fail_count",
        "none_count",
        "uuid",
        "fleet_synced_utc",
        "marginal_count",
        "batch_uuid",
        "socket"}},
      {"steps", {"id", "run_id", "idx", "name", "start_utc", "end_utc", "status", "message"}},
      {"measurements",
       {"id", "run_id", "step_id", "name", "value", "unit", "low_limit", "high_limit", "expected",
        "std_error", "verdict", "recorded_utc", "marginal_low", "marginal_high"}},
      {"artifacts",
       {"id", "run_id", "kind", "path", "size_bytes", "sha256", "recorded_utc", "complete"}},
      {"station_identity", {"id", "uuid", "created_utc"}},
      {"fleet_sync",
       {"id", "target", "last_attempt_utc", "last_success_utc", "last_error", "last_error_utc",
        "last_uploaded"}},
      {"run_events", {"id", "run_id", "kind", "actor", "client", "detail", "recorded_utc"}},
  };
  for (const auto& [table, cols] : expected) EXPECT_EQ(columns_of(db, table), cols) << table;
  EXPECT_EQ(scalar(db,
                   "SELECT COUNT(*) FROM sqlite_master WHERE type = 'index' AND name IN "
                   "('runs_history', 'runs_by_unit', 'measurements_by_run', 'runs_uuid', "
                   "'runs_fleet_pending', 'runs_by_batch')"),
            6);
}

TEST(Schema, VerdictCountsFollowEveryChangeToMeasurements) {
  TempDir dir;
  const auto path = dir.file("hilt.db");
  RunId run_a = 0;
  RunId run_b = 0;
  {
    ResultsStore store = ResultsStore::open(path);
    run_a = store.begin_run(testing::sample_run_start(store));
    run_b = store.begin_run(testing::sample_run_start(store));
    const StepId step = store.begin_step(run_a, 0, "s");
    for (int i = 0; i < 30; ++i) {
      store.add_measurement(run_a, step, {.name = "m", .verdict = static_cast<Verdict>(i % 3)});
    }
    store.finish_run(run_a, RunStatus::kPassed, "");
    store.finish_run(run_b, RunStatus::kPassed, "");
  }
  sqlite::Database db(path, SQLITE_OPEN_READWRITE);
  // Settled when the runs ended; hand edits with the sqlite3 shell keep them right.
  EXPECT_EQ(scalar(db, "SELECT pass_count FROM runs WHERE id = " + std::to_string(run_a)), 10);
  db.exec("DELETE FROM measurements WHERE id IN (1, 2)");            // one pass, one fail
  db.exec("UPDATE measurements SET verdict = 'fail' WHERE id = 3");  // none -> fail
  sqlite::Statement move(db, "UPDATE measurements SET run_id = ? WHERE id = 4");  // pass -> run b
  move.bind(1, run_b).run();
  const std::string counted =
      "SELECT COUNT(*) FROM runs r WHERE pass_count != (SELECT COUNT(*) FROM measurements m "
      "WHERE m.run_id = r.id AND verdict = 'pass') OR fail_count != (SELECT COUNT(*) FROM "
      "measurements m WHERE m.run_id = r.id AND verdict = 'fail') OR none_count != (SELECT "
      "COUNT(*) FROM measurements m WHERE m.run_id = r.id AND verdict = 'none')";
  EXPECT_EQ(scalar(db, counted), 0);
  EXPECT_EQ(scalar(db, "SELECT pass_count FROM runs WHERE id = " + std::to_string(run_a)), 8);
  EXPECT_EQ(scalar(db, "SELECT fail_count FROM runs WHERE id = " + std::to_string(run_a)), 10);
  EXPECT_EQ(scalar(db, "SELECT none_count FROM runs WHERE id = " + std::to_string(run_a)), 9);
  EXPECT_EQ(scalar(db, "SELECT pass_count FROM runs WHERE id = " + std::to_string(run_b)), 1);
}

TEST(Schema, VerdictCountsOfARunningRunAreCountedLiveAndSettledWhenItEnds) {
  TempDir dir;
  const auto path = dir.file("hilt.db");
  ResultsStore store = ResultsStore::open(path);
  const RunId run = store.begin_run(testing::sample_run_start(store));
  const StepId step = store.begin_step(run, 0, "s");
  for (int i = 0; i < 7; ++i) {
    store.add_measurement(run, step,
                          {.name = "m", .verdict = i < 4 ? Verdict::kPass : Verdict::kFail});
  }
  // While running: the stored columns are not touched per insert; readers count.
  sqlite::Database db(path, SQLITE_OPEN_READONLY);
  EXPECT_EQ(scalar(db, "SELECT pass_count + fail_count FROM runs"), 0);
  const RunSummary live = store.run(run).summary;
  EXPECT_EQ(live.pass_count, 4);
  EXPECT_EQ(live.fail_count, 3);
  ASSERT_EQ(store.history({}).size(), 1u);
  EXPECT_EQ(store.history({})[0].fail_count, 3);
  store.finish_run(run, RunStatus::kFailed, "dt_ge_s");
  EXPECT_EQ(scalar(db, "SELECT pass_count FROM runs"), 4);
  EXPECT_EQ(scalar(db, "SELECT fail_count FROM runs"), 3);
  EXPECT_EQ(store.history({})[0].fail_count, 3);
  // A measurement added after the end (not what hilt does, but possible by hand) is counted.
  store.add_measurement(run, step, {.name = "late", .verdict = Verdict::kNone});
  EXPECT_EQ(scalar(db, "SELECT none_count FROM runs"), 1);
}

TEST(Schema, Version2FileMigratesWithItsCountsKept) {
  TempDir dir;
  const auto path = dir.file("hilt.db");
  {
    sqlite::Database db(path, kOpenRw);
    migrate_to(db, 2);
    db.exec(R"sql(
      INSERT INTO units (id, serial_number) VALUES (1, 'SN');
      INSERT INTO stations (id, name) VALUES (1, 'lab');
      INSERT INTO procedures (id, name, version, sha256, text) VALUES (1, 'p', '1', 'h', 't');
      INSERT INTO runs (id, unit_id, station_id, procedure_id, start_utc, status)
        VALUES (1, 1, 1, 1, '2026-01-01T00:00:00.000Z', 'passed'),
               (2, 1, 1, 1, '2026-01-02T00:00:00.000Z', 'running');
      INSERT INTO steps (id, run_id, idx, name, start_utc, status)
        VALUES (1, 1, 0, 's', '2026-01-01T00:00:00.000Z', 'passed'),
               (2, 2, 0, 's', '2026-01-02T00:00:00.000Z', 'running');
      INSERT INTO measurements (run_id, step_id, name, verdict, recorded_utc)
        VALUES (1, 1, 'a', 'pass', 'x'), (1, 1, 'b', 'fail', 'x'), (2, 2, 'c', 'pass', 'x');
    )sql");
    EXPECT_EQ(scalar(db, "SELECT pass_count FROM runs WHERE id = 2"), 1);  // v2: per insert
  }
  OpenOptions options;
  options.recover_interrupted = false;
  ResultsStore store = ResultsStore::open(path, options);
  EXPECT_EQ(store.open_report().version_found, 2);
  EXPECT_EQ(store.open_report().version_now, schema_version());
  EXPECT_EQ(store.run(1).summary.pass_count, 1);
  EXPECT_EQ(store.run(1).summary.fail_count, 1);
  EXPECT_EQ(store.run(2).summary.pass_count, 1);
  store.finish_run(2, RunStatus::kPassed, "");
  EXPECT_EQ(store.run(2).summary.pass_count, 1);
}

// Version 7 UUID text: its first 48 bits are the Unix milliseconds.
std::int64_t uuid_ms(const std::string& uuid) {
  return std::stoll(uuid.substr(0, 8) + uuid.substr(9, 4), nullptr, 16);
}

TEST(Schema, Version4GivesEveryExistingRunAUuidFromItsStartAndTheStationOne) {
  for (const int from : {1, 2, 3}) {
    TempDir dir;
    const auto path = dir.file("hilt.db");
    {
      sqlite::Database db(path, kOpenRw);
      migrate_to(db, from);
      db.exec(R"sql(
        INSERT INTO units (id, serial_number) VALUES (1, 'SN');
        INSERT INTO stations (id, name) VALUES (1, 'lab');
        INSERT INTO procedures (id, name, version, sha256, text) VALUES (1, 'p', '1', 'h', 't');
        INSERT INTO runs (id, unit_id, station_id, procedure_id, start_utc, end_utc, status)
          VALUES (1, 1, 1, 1, '2026-01-02T03:04:05.678Z', '2026-01-02T04:00:00.000Z', 'passed'),
                 (2, 1, 1, 1, '2026-01-02T03:04:05.678Z', '2026-01-02T04:00:00.000Z', 'failed'),
                 (3, 1, 1, 1, '2027-06-30T23:59:59.999Z', NULL, 'running');
      )sql");
    }
    OpenOptions options;
    options.recover_interrupted = false;
    ResultsStore store = ResultsStore::open(path, options);
    EXPECT_EQ(store.open_report().version_found, from);
    std::set<std::string> uuids;
    for (const RunId run : {1, 2, 3}) {
      const std::string uuid = store.run(run).uuid;
      EXPECT_TRUE(is_uuid(uuid)) << uuid;
      EXPECT_EQ(uuid[14], '7') << "version 7: " << uuid;
      EXPECT_NE(std::string("89ab").find(uuid[19]), std::string::npos) << "variant: " << uuid;
      uuids.insert(uuid);
    }
    EXPECT_EQ(uuids.size(), 3u) << "same start, different UUIDs";
    EXPECT_EQ(uuid_ms(store.run(1).uuid), 1767323045678);  // 2026-01-02T03:04:05.678Z
    EXPECT_EQ(uuid_ms(store.run(3).uuid), 1814399999999);  // 2027-06-30T23:59:59.999Z
    EXPECT_TRUE(is_uuid(store.station_uuid()));
    // Every finished run is in the outbox, the running one is not.
    EXPECT_EQ(store.outbox(10), (std::vector<RunId>{1, 2}));
    EXPECT_EQ(store.fleet_sync_status().pending, 2u);
    EXPECT_EQ(store.fleet_sync_status().last_attempt_utc, "");
  }
}

TEST(Schema, NewRunsGetDistinctTimeOrderedUuids) {
  TempDir dir;
  ResultsStore store = ResultsStore::open(dir.file("hilt.db"));
  const std::string station = store.station_uuid();
  std::string previous;
  for (int i = 0; i < 20; ++i) {
    const std::string uuid = store.run(store.begin_run(testing::sample_run_start(store))).uuid;
    EXPECT_TRUE(is_uuid(uuid));
    EXPECT_NE(uuid, previous);
    EXPECT_GE(uuid_ms(uuid), previous.empty() ? 0 : uuid_ms(previous));
    previous = uuid;
  }
  EXPECT_EQ(ResultsStore::open(dir.file("hilt.db")).station_uuid(), station);  // kept
  EXPECT_NE(station, previous);
}

TEST(Schema, Version3FileMigratesToRunEventsWithItsRunsKept) {
  TempDir dir;
  const auto path = dir.file("hilt.db");
  {
    sqlite::Database db(path, kOpenRw);
    migrate_to(db, 3);
    db.exec(R"sql(
      INSERT INTO units (id, serial_number) VALUES (1, 'SN');
      INSERT INTO stations (id, name) VALUES (1, 'lab');
      INSERT INTO procedures (id, name, version, sha256, text) VALUES (1, 'p', '1', 'h', 't');
      INSERT INTO runs (id, unit_id, station_id, procedure_id, operator, start_utc, status, reason)
        VALUES (1, 1, 1, 1, 'ann', '2026-01-01T00:00:00.000Z', 'aborted', 'by ann');
    )sql");
  }
  OpenOptions options;
  options.recover_interrupted = false;
  {
    ResultsStore store = ResultsStore::open(path, options);
    EXPECT_EQ(store.open_report().version_found, 3);
    EXPECT_EQ(store.open_report().version_now, schema_version());
    ASSERT_TRUE(store.open_report().backup.has_value());
    const RunRecord old = store.run(1);
    EXPECT_EQ(old.summary.operator_name, "ann");
    EXPECT_EQ(old.summary.status, RunStatus::kAborted);
    EXPECT_TRUE(old.events.empty());  // nothing invented for runs before version 4
    store.add_run_event(1, {"abort", "bob", "127.0.0.1:50000", "aborted from the panel"});
    store.add_run_event(1, {"prompt", "bob", "terminal", "continue"});
  }
  ResultsStore store = ResultsStore::open(path, options);
  const RunRecord run = store.run(1);
  ASSERT_EQ(run.events.size(), 2u);
  EXPECT_EQ(run.events[0].event.kind, "abort");
  EXPECT_EQ(run.events[0].event.actor, "bob");
  EXPECT_EQ(run.events[0].event.client, "127.0.0.1:50000");
  EXPECT_EQ(run.events[1].event.detail, "continue");
  // The kinds are checked by the schema, and events go with their run.
  sqlite::Database db(path, SQLITE_OPEN_READWRITE);
  EXPECT_THROW(db.exec("INSERT INTO run_events (run_id, kind, recorded_utc) VALUES (1, 'x', 'y')"),
               DbError);
  db.exec("PRAGMA foreign_keys = ON");
  db.exec("DELETE FROM runs WHERE id = 1");
  EXPECT_EQ(scalar(db, "SELECT COUNT(*) FROM run_events"), 0);
}

// Version 5 rebuilds the measurements table (its verdict CHECK gains 'marginal'): every row keeps
// its id and values, the counts of finished runs stay, and the counting triggers work on the new
// table, marginal ones included.
TEST(Schema, Version4FileMigratesToMarginalResultsWithItsMeasurementsKept) {
  TempDir dir;
  const auto path = dir.file("hilt.db");
  {
    sqlite::Database db(path, kOpenRw);
    migrate_to(db, 4);
    db.exec(R"sql(
      INSERT INTO units (id, serial_number) VALUES (1, 'SN');
      INSERT INTO stations (id, name) VALUES (1, 'lab');
      INSERT INTO procedures (id, name, version, sha256, text) VALUES (1, 'p', '1', 'h', 't');
      INSERT INTO runs (id, unit_id, station_id, procedure_id, operator, start_utc, end_utc,
                        status, uuid)
        VALUES (3, 1, 1, 1, 'ann', '2026-01-01T00:00:00.000Z', '2026-01-01T01:00:00.000Z',
                'running', '01890000-0000-7000-8000-000000000003');
      INSERT INTO steps (id, run_id, idx, name, start_utc, status)
        VALUES (1, 3, 0, 'estimate', '2026-01-01T00:00:00.000Z', 'passed');
      INSERT INTO measurements (id, run_id, step_id, name, value, unit, low_limit, high_limit,
                                expected, std_error, verdict, recorded_utc)
        VALUES (11, 3, 1, 'dt_ge_s', 3.5e-4, 's', -2e-3, 2e-3, NULL, 1e-7, 'pass', 't1'),
               (12, 3, 1, 'linear', 1, '', NULL, NULL, 1, NULL, 'pass', 't2'),
               (13, 3, 1, 'dt_ga_s', 3e-3, 's', -2e-3, 2e-3, NULL, 2e-6, 'fail', 't3'),
               (14, 3, 1, 'rates', 3, '', NULL, NULL, NULL, NULL, 'none', 't4');
      UPDATE runs SET status = 'failed' WHERE id = 3;
    )sql");
    EXPECT_EQ(scalar(db, "SELECT pass_count * 100 + fail_count * 10 + none_count FROM runs"), 211);
  }
  OpenOptions options;
  options.recover_interrupted = false;
  ResultsStore store = ResultsStore::open(path, options);
  EXPECT_EQ(store.open_report().version_found, 4);
  EXPECT_EQ(store.open_report().version_now, schema_version());
  ASSERT_TRUE(store.open_report().backup.has_value());
  EXPECT_TRUE(std::filesystem::exists(*store.open_report().backup));
  const RunRecord old = store.run(3);
  EXPECT_EQ(old.summary.pass_count, 2);
  EXPECT_EQ(old.summary.fail_count, 1);
  EXPECT_EQ(old.summary.none_count, 1);
  EXPECT_EQ(old.summary.marginal_count, 0);
  EXPECT_FALSE(old.summary.marginal());
  ASSERT_EQ(old.steps.size(), 1u);
  ASSERT_EQ(old.steps[0].measurements.size(), 4u);
  const MeasurementRecord& dt_ge = old.steps[0].measurements[0];
  EXPECT_EQ(dt_ge.id, 11);
  EXPECT_EQ(dt_ge.recorded_utc, "t1");
  EXPECT_EQ(dt_ge.measurement.value, 3.5e-4);
  EXPECT_EQ(dt_ge.measurement.low, -2e-3);
  EXPECT_EQ(dt_ge.measurement.std_error, 1e-7);
  EXPECT_FALSE(dt_ge.measurement.marginal_high);
  EXPECT_EQ(old.steps[0].measurements[1].measurement.expected, true);
  EXPECT_EQ(old.steps[0].measurements[2].measurement.verdict, Verdict::kFail);

  // New runs store marginal verdicts and bands; the counts settle with the run.
  const RunId run = store.begin_run(testing::sample_run_start(store));
  const StepId step = store.begin_step(run, 0, "verify");
  store.add_measurement(run, step,
                        {.name = "dt_ge_s",
                         .value = 8e-6,
                         .unit = "s",
                         .low = -1e-5,
                         .high = 1e-5,
                         .marginal_low = -7e-6,
                         .marginal_high = 7e-6,
                         .verdict = Verdict::kMarginal});
  store.add_measurement(run, step, {.name = "x", .value = 1, .low = 0, .verdict = Verdict::kPass});
  EXPECT_EQ(store.run(run).summary.marginal_count, 1);  // counted live while running
  store.finish_run(run, RunStatus::kPassed, "");
  const RunRecord now = store.run(run);
  EXPECT_EQ(now.summary.marginal_count, 1);
  EXPECT_EQ(now.summary.pass_count, 1);
  EXPECT_TRUE(now.summary.marginal());
  EXPECT_EQ(now.steps[0].measurements[0].measurement.marginal_low, -7e-6);
  EXPECT_EQ(now.steps[0].measurements[0].measurement.verdict, Verdict::kMarginal);
  HistoryFilter marginal_only;
  marginal_only.marginal_only = true;
  const std::vector<RunSummary> marginal_runs = store.history(marginal_only);
  ASSERT_EQ(marginal_runs.size(), 1u);
  EXPECT_EQ(marginal_runs[0].id, run);
  EXPECT_EQ(marginal_runs[0].marginal_count, 1);

  sqlite::Database db(path, SQLITE_OPEN_READWRITE);
  EXPECT_EQ(scalar(db,
                   "SELECT COUNT(*) FROM sqlite_master WHERE name IN ('measurements_by_run', "
                   "'runs_history', 'measurements_count_insert', 'measurements_count_delete', "
                   "'measurements_count_update', 'runs_counts_settle')"),
            6);
  db.exec("UPDATE measurements SET verdict = 'pass' WHERE verdict = 'marginal'");
  EXPECT_EQ(scalar(db, "SELECT marginal_count * 10 + pass_count FROM runs WHERE id = " +
                           std::to_string(run)),
            2);
  EXPECT_THROW(db.exec("UPDATE measurements SET verdict = 'so-so' WHERE id = 11"), DbError);
  db.exec("PRAGMA foreign_keys = ON");
  EXPECT_EQ(scalar(db, "SELECT COUNT(*) FROM pragma_foreign_key_check"), 0);
  db.exec("DELETE FROM runs WHERE id = 3");
  EXPECT_EQ(scalar(db, "SELECT COUNT(*) FROM measurements WHERE run_id = 3"), 0);
}

TEST(Schema, Version5FileMigratesToBatchesWithItsRunsOnTheirOwn) {
  TempDir dir;
  const auto path = dir.file("hilt.db");
  {
    sqlite::Database db(path, kOpenRw);
    migrate_to(db, 5);
    db.exec(R"sql(
      INSERT INTO units (id, serial_number) VALUES (1, 'SN');
      INSERT INTO stations (id, name) VALUES (1, 'lab');
      INSERT INTO procedures (id, name, version, sha256, text) VALUES (1, 'p', '1', 'h', 't');
      INSERT INTO runs (id, unit_id, station_id, procedure_id, operator, start_utc, end_utc,
                        status, uuid)
        VALUES (4, 1, 1, 1, 'ann', '2026-01-01T00:00:00.000Z', '2026-01-01T01:00:00.000Z',
                'running', '01890000-0000-7000-8000-000000000004');
      INSERT INTO steps (id, run_id, idx, name, start_utc, status)
        VALUES (1, 4, 0, 'estimate', '2026-01-01T00:00:00.000Z', 'passed');
      INSERT INTO measurements (id, run_id, step_id, name, value, unit, verdict, recorded_utc)
        VALUES (11, 4, 1, 'dt_ge_s', 3.5e-4, 's', 'pass', 't1');
      UPDATE runs SET status = 'passed' WHERE id = 4;
    )sql");
  }
  OpenOptions options;
  options.recover_interrupted = false;
  ResultsStore store = ResultsStore::open(path, options);
  EXPECT_EQ(store.open_report().version_found, 5);
  EXPECT_EQ(store.open_report().version_now, 6);
  ASSERT_TRUE(store.open_report().backup.has_value());
  const RunRecord old = store.run(4);
  EXPECT_EQ(old.summary.pass_count, 1);
  EXPECT_EQ(old.summary.batch_uuid, "");  // a run on its own, as every run before batches
  EXPECT_EQ(old.summary.socket, "");
  EXPECT_TRUE(old.batch.empty());
  // New runs of one batch: each its socket, the batch's UUID, found by it (or its start).
  const RunStart base{1, 1, 1, "bob", "", "", "", "01929d24-0000-7000-8000-00000000b001", ""};
  for (const char* socket : {"B", "A"}) {
    RunStart start = base;
    start.socket = socket;
    store.finish_run(store.begin_run(start), RunStatus::kPassed, "");
  }
  HistoryFilter batch;
  batch.batch_uuid = "01929d24-0000";
  const std::vector<RunSummary> runs = store.history(batch);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].socket, "A");
  EXPECT_EQ(runs[1].batch_uuid, "01929d24-0000-7000-8000-00000000b001");
  const RunRecord one = store.run(runs[1].id);
  ASSERT_EQ(one.batch.size(), 2u);
  EXPECT_EQ(one.batch[0].socket, "A");  // by socket
  EXPECT_EQ(one.batch[1].id, runs[1].id);
  EXPECT_EQ(store.history().size(), 3u);
  batch.batch_uuid = "01929d25";
  EXPECT_TRUE(store.history(batch).empty());
}

TEST(Schema, StatusColumnsRejectUnknownValues) {
  TempDir dir;
  { ResultsStore store = ResultsStore::open(dir.file("hilt.db")); }
  sqlite::Database db(dir.file("hilt.db"), SQLITE_OPEN_READWRITE);
  db.exec("INSERT INTO units (serial_number) VALUES ('u')");
  db.exec("INSERT INTO stations (name) VALUES ('s')");
  db.exec("INSERT INTO procedures (name, version, sha256, text) VALUES ('p', '1', 'h', 't')");
  EXPECT_THROW(db.exec("INSERT INTO runs (unit_id, station_id, procedure_id, start_utc, status) "
                       "VALUES (1, 1, 1, 'x', 'maybe')"),
               DbError);
}

TEST(Schema, Version1FileMigratesInPlaceWithBackupFirst) {
  TempDir dir;
  const auto path = dir.file("hilt.db");
  write_version1_file(path);
  const std::string v1_sha = sha256_file_hex(path);
  {
    ResultsStore store = ResultsStore::open(path);
    const OpenReport& report = store.open_report();
    EXPECT_EQ(report.version_found, 1);
    EXPECT_EQ(report.version_now, schema_version());
    ASSERT_TRUE(report.backup.has_value());
    EXPECT_EQ(*report.backup, std::filesystem::path(path.string() + ".v1.bak"));
    // The old data reads through the new API; the new columns are empty.
    const RunRecord run = store.run(7);
    EXPECT_EQ(run.summary.unit_serial, "SN-OLD");
    EXPECT_EQ(run.summary.status, RunStatus::kPassed);
    EXPECT_EQ(run.summary.pass_count, 1);
    ASSERT_EQ(run.steps.size(), 1u);
    ASSERT_EQ(run.steps[0].measurements.size(), 1u);
    const Measurement& m = run.steps[0].measurements[0].measurement;
    EXPECT_EQ(m.value, 3.5e-4);
    EXPECT_EQ(m.low, -2e-3);
    EXPECT_FALSE(m.expected.has_value());
    EXPECT_FALSE(m.std_error.has_value());
    // And new writes use the new columns.
    const StepId step = store.begin_step(7, 1, "verify");
    Measurement linear{.name = "linear", .value = 1, .expected = true, .std_error = 0.5};
    linear.verdict = judge(linear);
    store.add_measurement(7, step, linear);
    EXPECT_EQ(store.run(7).steps[1].measurements[0].measurement.expected, true);
  }
  // The backup is a complete version-1 database with the old data.
  sqlite::Database backup(path.string() + ".v1.bak", SQLITE_OPEN_READONLY);
  EXPECT_EQ(read_user_version(backup), 1);
  EXPECT_EQ(scalar(backup, "SELECT COUNT(*) FROM measurements"), 1);
  EXPECT_EQ(columns_of(backup, "measurements").count("expected"), 0u);
  EXPECT_NE(sha256_file_hex(path), v1_sha);
  // A second open finds the current version: no second backup.
  ResultsStore again = ResultsStore::open(path);
  EXPECT_FALSE(again.open_report().backup.has_value());
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".v1-2.bak"));
}

TEST(Schema, ExistingBackupIsNeverOverwritten) {
  TempDir dir;
  const auto path = dir.file("hilt.db");
  write_version1_file(path);
  { std::ofstream(path.string() + ".v1.bak") << "an older backup"; }
  ResultsStore store = ResultsStore::open(path);
  EXPECT_EQ(store.open_report().backup, std::filesystem::path(path.string() + ".v1-2.bak"));
  std::ifstream old(path.string() + ".v1.bak");
  std::string text;
  std::getline(old, text);
  EXPECT_EQ(text, "an older backup");
}

TEST(Schema, FailedMigrationRollsBackToVersion1) {
  TempDir dir;
  const auto path = dir.file("hilt.db");
  write_version1_file(path);
  {
    // A hand-made index with the name version 2 uses makes the migration fail half-way.
    sqlite::Database db(path, SQLITE_OPEN_READWRITE);
    db.exec("CREATE INDEX artifacts_by_run ON artifacts(kind)");
  }
  EXPECT_THROW(ResultsStore::open(path), DbError);
  sqlite::Database db(path, SQLITE_OPEN_READWRITE);
  EXPECT_EQ(read_user_version(db), 1);
  // The ALTER TABLEs earlier in the migration were rolled back with the rest.
  EXPECT_EQ(columns_of(db, "measurements").count("expected"), 0u);
  EXPECT_EQ(scalar(db, "SELECT COUNT(*) FROM measurements"), 1);
  EXPECT_TRUE(std::filesystem::exists(path.string() + ".v1.bak"));
}

TEST(Schema, OlderVersionWithoutMigrationIsAClearError) {
  TempDir dir;
  const auto path = dir.file("hilt.db");
  write_version1_file(path);
  const std::string sha = sha256_file_hex(path);
  OpenOptions options;
  options.migrate = false;
  try {
    ResultsStore::open(path, options);
    FAIL() << "an older schema must not open without migration";
  } catch (const DbError& e) {
    EXPECT_THAT(e.what(), HasSubstr("hilt db migrate"));
    EXPECT_THAT(e.what(), HasSubstr(path.string()));
  }
  EXPECT_EQ(sha256_file_hex(path), sha);
}

TEST(Schema, NewerVersionIsRefusedAndLeftUnchanged) {
  TempDir dir;
  const auto path = dir.file("hilt.db");
  { ResultsStore store = ResultsStore::open(path); }
  {
    sqlite::Database db(path, SQLITE_OPEN_READWRITE);
    db.exec("PRAGMA user_version = 99");
  }
  const std::string sha = sha256_file_hex(path);
  try {
    ResultsStore::open(path);
    FAIL() << "a newer schema must be refused";
  } catch (const DbError& e) {
    EXPECT_THAT(e.what(), HasSubstr("version 99 is newer"));
    EXPECT_THAT(e.what(), HasSubstr(path.string()));
  }
  EXPECT_EQ(sha256_file_hex(path), sha);
  const CheckResult check = check_database(path);
  EXPECT_FALSE(check.ok);
  EXPECT_EQ(check.version, 99);
}

std::string write_garbage(const std::filesystem::path& path, std::size_t bytes) {
  std::mt19937 random(42);
  std::string data(bytes, '\0');
  for (char& c : data) c = static_cast<char>(random() & 0xff);
  std::ofstream(path, std::ios::binary) << data;
  return sha256_file_hex(path);
}

TEST(Schema, GarbageFileIsRefusedWithItsNameAndLeftUnchanged) {
  TempDir dir;
  const auto path = dir.file("hilt.db");
  const std::string sha = write_garbage(path, 10000);
  for (const bool existing_only : {false, true}) {
    try {
      if (existing_only) {
        open_existing(path);
      } else {
        ResultsStore::open(path);
      }
      FAIL() << "garbage must not open";
    } catch (const DbError& e) {
      EXPECT_THAT(e.what(), HasSubstr(path.string()));
      EXPECT_THAT(e.what(), HasSubstr("not an SQLite database"));
    }
  }
  EXPECT_EQ(sha256_file_hex(path), sha);
  EXPECT_EQ(std::filesystem::file_size(path), 10000u);
  const CheckResult check = check_database(path);
  EXPECT_FALSE(check.ok);
  ASSERT_FALSE(check.problems.empty());
  EXPECT_THAT(check.problems[0], HasSubstr("not an SQLite database"));
  EXPECT_EQ(sha256_file_hex(path), sha);
}

TEST(Schema, CheckFindsDamagedPagesAndPassesAHealthyFile) {
  TempDir dir;
  const auto path = dir.file("hilt.db");
  {
    ResultsStore store = ResultsStore::open(path);
    const RunId run = store.begin_run(testing::sample_run_start(store));
    const StepId step = store.begin_step(run, 0, "capture");
    for (int i = 0; i < 2000; ++i) {
      store.add_measurement(run, step, {.name = "m" + std::to_string(i), .value = i * 1.0});
    }
  }  // last connection closed: WAL checkpointed into the main file
  const CheckResult healthy = check_database(path);
  EXPECT_TRUE(healthy.ok) << (healthy.problems.empty() ? "" : healthy.problems[0]);
  EXPECT_EQ(healthy.version, schema_version());
  {
    // Overwrite the middle of the file (b-tree pages, not the header) with garbage.
    std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
    const auto size = static_cast<std::streamoff>(std::filesystem::file_size(path));
    file.seekp(size / 2);
    const std::string junk(8192, '\x5a');
    file.write(junk.data(), static_cast<std::streamsize>(junk.size()));
  }
  const CheckResult damaged = check_database(path);
  EXPECT_FALSE(damaged.ok);
  ASSERT_FALSE(damaged.problems.empty());
}

TEST(Schema, MissingFileIsAnErrorForReadersAndCreatedForWriters) {
  TempDir dir;
  const auto path = dir.file("none.db");
  try {
    open_existing(path);
    FAIL() << "readers must not create a database";
  } catch (const DbError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path.string()));
    EXPECT_THAT(e.what(), HasSubstr("no such file"));
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(check_database(path).ok);
  ResultsStore::open(path);
  EXPECT_TRUE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace hilt::db
