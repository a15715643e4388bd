// Replication of stations' runs to a real PostgreSQL: counts, idempotence, failures mid-way, two
// stations at once, a wrong station clock, bad input. Nothing is mocked.
#include "db/fleet/sync.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <map>
#include <set>
#include <thread>

#include "db/fleet/central_schema.hpp"
#include "db/fleet/fleet_queries.hpp"
#include "tests/fleet/fleet_server.hpp"
#include "tests/fleet/local_station.hpp"
#include "tests/support/eventually.hpp"

namespace hilt::fleet {
namespace {

using testing::central_count;
using testing::connect;
using ::testing::HasSubstr;
using testing::LocalStation;
using ::testing::Not;
using testing::RunSpec;
using testing::server;

using namespace std::chrono_literals;

constexpr double kClockTolS = 5.0;  // a test's own timing slack for clock offsets

class Sync : public ::testing::Test {
 protected:
  void SetUp() override {
    HILT_NEED_POSTGRES();
    database_ = testing::fresh_database();
    target_ = {server()->url(database_), "test"};
  }
  std::int64_t central(const std::string& sql) { return central_count(database_, sql); }

  std::string database_;
  FleetTarget target_;
};

// Every measurement of the station, by (run uuid, local id), as the central server must hold it.
struct Row {
  std::string name;
  double value = 0;
  std::optional<double> low, high, std_error;
  std::optional<bool> expected;
  std::string verdict;
  int step_idx = 0;
  bool operator==(const Row&) const = default;
};
using Rows = std::map<std::pair<std::string, std::int64_t>, Row>;

Rows local_rows(db::ResultsStore& store) {
  Rows rows;
  for (const db::RunSummary& s : store.history()) {
    const db::RunRecord run = store.run(s.id);
    for (const db::StepRecord& step : run.steps)
      for (const db::MeasurementRecord& m : step.measurements)
        rows[{run.uuid, m.id}] = {m.measurement.name,
                                  m.measurement.value,
                                  m.measurement.low,
                                  m.measurement.high,
                                  m.measurement.std_error,
                                  m.measurement.expected,
                                  std::string(hilt::to_string(m.measurement.verdict)),
                                  step.index};
  }
  return rows;
}

Rows central_rows(const std::string& database, const std::string& station_uuid) {
  pg::Connection c = connect(database);
  const pg::Result r = c.exec(
      "SELECT m.run_uuid, m.local_id, m.name, m.value, m.low_limit, m.high_limit, m.std_error, "
      "m.expected, m.verdict, m.step_idx FROM hilt.measurements m JOIN hilt.runs r ON "
      "r.uuid = m.run_uuid WHERE r.station_uuid = $1",
      {station_uuid});
  Rows rows;
  for (int i = 0; i < r.rows(); ++i) {
    Row row{r.get_text(i, 2),
            r.get_double(i, 3),
            r.get_optional_double(i, 4),
            r.get_optional_double(i, 5),
            r.get_optional_double(i, 6),
            std::nullopt,
            r.get_text(i, 8),
            static_cast<int>(r.get_int64(i, 9))};
    if (!r.is_null(i, 7)) row.expected = r.text(i, 7) == "t";
    rows[{r.get_text(i, 0), r.get_int64(i, 1)}] = row;
  }
  return rows;
}

TEST_F(Sync, TwoStationsCentralCountsAreTheSumMeasurementByMeasurement) {
  LocalStation a, b;
  for (int i = 0; i < 7; ++i)
    a.add_run({.serial = "SN-A" + std::to_string(i), .extra_measurements = i});
  for (int i = 0; i < 5; ++i)
    b.add_run({.serial = "SN-B" + std::to_string(i),
               .extra_measurements = 10 + i,
               .status = i == 4 ? RunStatus::kFailed : RunStatus::kPassed,
               .station = "lab-2"});
  SyncOptions options;
  options.runs_per_transaction = 3;  // several transactions per station
  const SyncReport ra = sync(a.store(), target_, options);
  const SyncReport rb = sync(b.store(), target_, options);
  EXPECT_EQ(ra.uploaded, 7u);
  EXPECT_EQ(rb.uploaded, 5u);
  EXPECT_EQ(ra.already_there + rb.already_there, 0u);
  EXPECT_EQ(ra.pending + rb.pending, 0u);

  const std::string measurements = "SELECT count(*) FROM measurements";
  EXPECT_EQ(central("SELECT count(*) FROM hilt.runs"), 12);
  EXPECT_EQ(central("SELECT count(*) FROM hilt.measurements"),
            a.count(measurements) + b.count(measurements));
  EXPECT_EQ(central("SELECT count(*) FROM hilt.steps"),
            a.count("SELECT count(*) FROM steps") + b.count("SELECT count(*) FROM steps"));
  EXPECT_EQ(central("SELECT count(*) FROM hilt.artifacts"), 12);
  EXPECT_EQ(central("SELECT count(*) FROM hilt.stations"), 2);
  EXPECT_EQ(central("SELECT count(*) FROM hilt.procedures"), 1);  // the same file on both
  // Measurement by measurement: name, value, limits, standard error, verdict, step.
  EXPECT_EQ(central_rows(database_, a.store().station_uuid()), local_rows(a.store()));
  EXPECT_EQ(central_rows(database_, b.store().station_uuid()), local_rows(b.store()));
  // Run traceability arrived with it.
  pg::Connection c = connect(database_);
  const db::RunRecord local = b.store().run(5);
  const pg::Result run = c.exec(
      "SELECT station_run_id, station_name, unit_serial, unit_model, operator, git_hash, status, "
      "fail_count, station_config_sha256 FROM hilt.runs WHERE uuid = $1",
      {local.uuid});
  ASSERT_EQ(run.rows(), 1);
  EXPECT_EQ(run.get_int64(0, 0), 5);
  EXPECT_EQ(run.get_text(0, 1), "lab-2");
  EXPECT_EQ(run.get_text(0, 2), "SN-B4");
  EXPECT_EQ(run.get_text(0, 3), "RINS-2A");
  EXPECT_EQ(run.get_text(0, 4), "tester");
  EXPECT_EQ(run.get_text(0, 5), "abcdef012345");
  EXPECT_EQ(run.get_text(0, 6), "failed");
  EXPECT_EQ(run.get_int64(0, 7), local.summary.fail_count);
  EXPECT_EQ(run.get_text(0, 8), std::string(64, 'c'));
  // And the station acknowledged each run.
  EXPECT_EQ(a.count("SELECT count(*) FROM runs WHERE fleet_synced_utc IS NOT NULL"), 7);
  EXPECT_FALSE(a.store().run(1).fleet_synced_utc.empty());
  EXPECT_TRUE(a.store().fleet_sync_status().last_attempt_ok());
  EXPECT_EQ(a.store().fleet_sync_status().last_uploaded, 7);
}

// All of the server's rows as text, received_at included.
std::string central_snapshot(const std::string& database) {
  pg::Connection c = connect(database);
  std::string text;
  for (const char* table : {"runs", "steps", "measurements", "artifacts", "procedures"}) {
    const pg::Result r = c.exec(std::string("SELECT md5(string_agg(t::text, '|' ORDER BY t::text)) "
                                            "FROM hilt.") +
                                table + " t");
    text += std::string(table) + ":" + r.get_text(0, 0) + "\n";
  }
  return text;
}

TEST_F(Sync, AReUploadChangesNothing) {
  LocalStation a;
  for (int i = 0; i < 6; ++i) a.add_run();
  ASSERT_EQ(sync(a.store(), target_).uploaded, 6u);
  const std::string before = central_snapshot(database_);
  a.forget_acknowledgements();
  const SyncReport again = sync(a.store(), target_);
  EXPECT_EQ(again.uploaded, 6u);
  EXPECT_EQ(again.already_there, 6u);
  EXPECT_EQ(central_snapshot(database_), before);
  EXPECT_EQ(central("SELECT count(*) FROM hilt.runs"), 6);
  // With nothing pending, a sync sends nothing and changes nothing.
  EXPECT_EQ(sync(a.store(), target_).uploaded, 0u);
  EXPECT_EQ(central_snapshot(database_), before);
}

TEST_F(Sync, RunningRunsWaitAndAReportAddedLaterFollows) {
  LocalStation a;
  const db::RunId done = a.add_run();
  const db::RunId running = a.add_run({.status = RunStatus::kRunning});
  EXPECT_EQ(sync(a.store(), target_).uploaded, 1u);
  EXPECT_EQ(central("SELECT count(*) FROM hilt.runs"), 1);
  const std::string received =
      connect(database_).exec("SELECT received_at::text FROM hilt.runs").get_text(0, 0);
  // A report written after the run was acknowledged puts it back in the outbox: the server gets
  // the new artifact; the run's rows stay as they were.
  a.store().add_artifact(done, {"report", "run-1-report.html", 999, std::string(64, 'f')});
  EXPECT_EQ(a.store().fleet_sync_status().pending, 1u);
  a.store().finish_run(running, RunStatus::kInterrupted, "interrupted: writer gone");
  const SyncReport second = sync(a.store(), target_);
  EXPECT_EQ(second.uploaded, 2u);
  EXPECT_EQ(second.already_there, 1u);
  EXPECT_EQ(central("SELECT count(*) FROM hilt.artifacts WHERE kind = 'report'"), 1);
  EXPECT_EQ(central("SELECT count(*) FROM hilt.runs WHERE status = 'interrupted'"), 1);
  EXPECT_EQ(connect(database_)
                .exec("SELECT received_at::text FROM hilt.runs WHERE station_run_id = 1")
                .get_text(0, 0),
            received);
}

TEST_F(Sync, ServerDownBeforeTheSyncIsAClearErrorAndALaterSyncSendsEverythingOnce) {
  LocalStation a;
  for (int i = 0; i < 4; ++i) a.add_run();
  ASSERT_EQ(sync(a.store(), target_).uploaded, 4u);
  for (int i = 0; i < 3; ++i) a.add_run();
  const std::string before = a.snapshot();
  server()->stop();
  try {
    sync(a.store(), target_);
    ADD_FAILURE() << "a stopped server must fail the sync";
  } catch (const FleetError& e) {
    EXPECT_TRUE(e.connection_problem());
    EXPECT_THAT(e.what(), HasSubstr("cannot connect"));
    EXPECT_THAT(e.what(), HasSubstr("127.0.0.1"));
    EXPECT_THAT(e.what(), HasSubstr("3 pending"));
  }
  server()->start();
  EXPECT_EQ(a.snapshot(), before);  // runs and acknowledgements untouched
  const db::FleetSyncStatus status = a.store().fleet_sync_status();
  EXPECT_EQ(status.pending, 3u);
  EXPECT_FALSE(status.last_attempt_ok());
  EXPECT_THAT(status.last_error, HasSubstr("cannot connect"));
  EXPECT_EQ(sync(a.store(), target_).uploaded, 3u);
  EXPECT_EQ(central("SELECT count(*) FROM hilt.runs"), 7);
  EXPECT_EQ(central("SELECT count(DISTINCT uuid) FROM hilt.runs"), 7);
  EXPECT_TRUE(a.store().fleet_sync_status().last_attempt_ok());
}

TEST_F(Sync, ServerStoppedDuringASyncKeepsWhatWasCommittedAndTheRestPending) {
  LocalStation a;
  for (int i = 0; i < 10; ++i) a.add_run();
  // After the first transaction commits, a session of the test holds the measurements table so
  // that the second one waits; then the server is stopped under it.
  std::optional<pg::Connection> locker;
  SyncOptions options;
  options.runs_per_transaction = 4;
  options.connect.application_name = "hilt sync under test";
  options.progress = [&](std::size_t done, std::size_t) {
    if (done != 4) return;
    locker.emplace(connect(database_));
    locker->exec("BEGIN");
    locker->exec("LOCK TABLE hilt.measurements IN SHARE MODE");
  };
  std::string error;
  bool lost = false;
  std::thread syncing([&] {
    try {
      sync(a.store(), target_, options);
    } catch (const FleetError& e) {
      error = e.what();
      lost = e.connection_problem();
    }
  });
  pg::Connection watcher = connect(database_);
  const bool waiting = hilt::testing::eventually(
      [&] {
        return watcher
                   .exec(
                       "SELECT count(*) FROM pg_stat_activity WHERE application_name = "
                       "'hilt sync under test' AND wait_event_type = 'Lock'")
                   .get_int64(0, 0) == 1;
      },
      20s);
  EXPECT_TRUE(waiting) << "the second transaction never waited for the lock";
  server()->stop();
  syncing.join();
  locker.reset();
  server()->start();
  EXPECT_TRUE(lost);
  EXPECT_THAT(error, HasSubstr("connection lost"));
  EXPECT_THAT(error, HasSubstr("4 run(s) uploaded before, 6 pending"));
  EXPECT_EQ(a.store().fleet_sync_status().pending, 6u);
  EXPECT_EQ(central("SELECT count(*) FROM hilt.runs"), 4);
  const SyncReport rest = sync(a.store(), target_);
  EXPECT_EQ(rest.uploaded, 6u);
  EXPECT_EQ(rest.already_there, 0u);
  EXPECT_EQ(central("SELECT count(*) FROM hilt.runs"), 10);
  EXPECT_EQ(central("SELECT count(*) FROM hilt.measurements"),
            a.count("SELECT count(*) FROM measurements"));
}

// Two stations syncing into a new central database at the same moment: both create the schema
// (one wins, the other waits on the migration lock), both send the same procedure, no deadlock,
// every run once.
TEST_F(Sync, TwoStationsSyncingAtTheSameTimeEachRunArrivesOnce) {
  LocalStation a, b;
  for (int i = 0; i < 40; ++i) {
    a.add_run({.serial = "A" + std::to_string(i)});
    b.add_run({.serial = "B" + std::to_string(i), .station = "lab-2"});
  }
  SyncOptions options;
  options.runs_per_transaction = 4;  // many small transactions interleave
  std::atomic<int> ready{0};
  SyncReport ra, rb;
  std::string error;
  auto sync_when_both_ready = [&](LocalStation& station, SyncReport& report) {
    try {
      ++ready;
      while (ready.load() < 2) std::this_thread::yield();
      report = sync(station.store(), target_, options);
    } catch (const std::exception& e) {
      error = e.what();
    }
  };
  std::thread ta(sync_when_both_ready, std::ref(a), std::ref(ra));
  std::thread tb(sync_when_both_ready, std::ref(b), std::ref(rb));
  ta.join();
  tb.join();
  EXPECT_EQ(error, "");
  EXPECT_EQ(ra.uploaded + rb.uploaded, 80u);
  EXPECT_EQ(central("SELECT count(*) FROM hilt.runs"), 80);
  EXPECT_EQ(central("SELECT count(*) FROM hilt.procedures"), 1);
  // Each migration once, though both stations found an empty server.
  EXPECT_EQ(central("SELECT count(*) FROM hilt.schema_version"), central_schema_version());
  EXPECT_EQ(
      central("SELECT count(*) FROM hilt.measurements"),
      a.count("SELECT count(*) FROM measurements") + b.count("SELECT count(*) FROM measurements"));
}

// The same station's outbox sent by two processes at once (hilt run's upload and a `hilt sync`):
// each run is on the server once, and both end with nothing pending.
TEST_F(Sync, OneStationSyncedTwiceAtOnceHasNoDuplicate) {
  LocalStation a;
  for (int i = 0; i < 30; ++i) a.add_run();
  db::ResultsStore second = db::ResultsStore::open(a.path());
  SyncOptions options;
  options.runs_per_transaction = 3;
  std::string error;
  std::thread other([&] {
    try {
      sync(second, target_, options);
    } catch (const std::exception& e) {
      error = e.what();
    }
  });
  sync(a.store(), target_, options);
  other.join();
  EXPECT_EQ(error, "");
  EXPECT_EQ(central("SELECT count(*) FROM hilt.runs"), 30);
  EXPECT_EQ(central("SELECT count(*) FROM hilt.measurements"),
            a.count("SELECT count(*) FROM measurements"));
  EXPECT_EQ(a.store().fleet_sync_status().pending, 0u);
}

TEST_F(Sync, AStationClockHoursWrongIsOrderedOnTheServersTimeScale) {
  using clock = std::chrono::system_clock;
  const auto now = clock::now();
  constexpr auto kWrong = -3h;  // station B's clock is three hours behind
  LocalStation a, b;
  // Real start times, 10 minutes apart: A at -50, -30, -10 min; B at -40, -20 min.
  for (const int minutes : {50, 30, 10})
    a.add_run({.serial = "A-" + std::to_string(minutes),
               .start_utc = testing::utc_text(now - std::chrono::minutes(minutes))});
  for (const int minutes : {40, 20})
    b.add_run({.serial = "B-" + std::to_string(minutes),
               .start_utc = testing::utc_text(now - std::chrono::minutes(minutes) + kWrong),
               .station = "lab-2"});
  const SyncReport ra = sync(a.store(), target_);
  SyncOptions wrong_clock;
  wrong_clock.station_clock = [&] { return clock::now() + kWrong; };
  const SyncReport rb = sync(b.store(), target_, wrong_clock);
  EXPECT_EQ(ra.clock_offset_applied_s, 0.0);
  EXPECT_LT(std::abs(ra.clock_offset_s), kClockToleranceS);
  EXPECT_NEAR(rb.clock_offset_s, 3 * 3600.0, kClockTolS);
  EXPECT_EQ(rb.clock_offset_applied_s, rb.clock_offset_s);

  pg::Connection c = connect(database_);
  std::vector<std::string> order;
  for (const FleetRunSummary& run : fleet_history(c, {})) order.push_back(run.summary.unit_serial);
  EXPECT_EQ(order, (std::vector<std::string>{"A-10", "B-20", "A-30", "B-40", "A-50"}));
  // The station's own times are kept; start_at is within the measurement's slack of the truth.
  const pg::Result b20 = c.exec(
      "SELECT extract(epoch FROM start_at), extract(epoch FROM start_utc), clock_offset_s "
      "FROM hilt.runs WHERE unit_serial = 'B-20'");
  const double truth = std::chrono::duration<double>((now - 20min).time_since_epoch()).count();
  EXPECT_NEAR(b20.get_double(0, 0), truth, kClockTolS);
  EXPECT_NEAR(b20.get_double(0, 1), truth - 3 * 3600.0, 0.01);
  EXPECT_NEAR(b20.get_double(0, 2), 3 * 3600.0, kClockTolS);
  EXPECT_NEAR(central("SELECT round(clock_offset_s) FROM hilt.stations WHERE name = 'lab-2'"),
              10800, kClockTolS);
}

TEST_F(Sync, AnUnreachableServerChangesNothingLocal) {
  LocalStation a;
  a.add_run();
  const std::string before = a.snapshot();
  // A port on which nothing listens.
  const FleetTarget nobody{"postgresql://hilt@127.0.0.1:1/none", "test"};
  try {
    sync(a.store(), nobody);
    ADD_FAILURE() << "must fail";
  } catch (const FleetError& e) {
    EXPECT_THAT(e.what(), HasSubstr("postgresql://hilt@127.0.0.1:1/none"));
    EXPECT_THAT(e.what(), HasSubstr("cannot connect"));
    EXPECT_THAT(e.what(), HasSubstr("refused"));
  }
  EXPECT_EQ(a.snapshot(), before);
  EXPECT_EQ(a.store().fleet_sync_status().pending, 1u);
}

TEST_F(Sync, WrongCredentialsAreAClearErrorWithoutThePassword) {
  LocalStation a;
  a.add_run();
  const std::string before = a.snapshot();
  const std::string wrong = "n0t-the-Right-one";
  const FleetTarget target{"postgresql://hilt:" + wrong +
                               "@127.0.0.1:" + std::to_string(server()->port()) + "/" + database_,
                           "HILT_FLEET_URL"};
  try {
    sync(a.store(), target);
    ADD_FAILURE() << "must fail";
  } catch (const FleetError& e) {
    EXPECT_THAT(e.what(), HasSubstr("password authentication failed for user \"hilt\""));
    EXPECT_THAT(e.what(), Not(HasSubstr(wrong)));
  }
  EXPECT_EQ(a.snapshot(), before);
  EXPECT_THAT(a.store().fleet_sync_status().last_error, Not(HasSubstr(wrong)));
  EXPECT_EQ(a.store().fleet_sync_status().target,
            "postgresql://hilt@127.0.0.1:" + std::to_string(server()->port()) + "/" + database_);
  EXPECT_EQ(central("SELECT count(*) FROM pg_namespace WHERE nspname = 'hilt'"), 0);
}

// A server at central version 1 (before marginal results) is upgraded by the first sync of a
// station that has them: the verdict, the band and the run's count arrive as the station has them.
TEST_F(Sync, MarginalResultsArriveAndUpgradeAVersion1Server) {
  {
    pg::Connection c = connect(database_);
    migrate_central_to(c, 1);
    EXPECT_EQ(read_central_version(c), 1);
  }
  LocalStation a;
  a.add_run({.serial = "SN-CLEAN"});
  const db::RunId marginal = a.add_run({.serial = "SN-EDGE", .dt_ge_marginal_s = 1e-4});
  ASSERT_TRUE(a.store().run(marginal).summary.marginal());
  EXPECT_EQ(sync(a.store(), target_).uploaded, 2u);
  pg::Connection c = connect(database_);
  EXPECT_EQ(read_central_version(c), central_schema_version());
  EXPECT_EQ(central("SELECT count(*) FROM hilt.measurements WHERE verdict = 'marginal'"), 1);
  const pg::Result m = c.exec(
      "SELECT m.name, m.value, m.marginal_low, m.marginal_high, r.unit_serial, r.marginal_count "
      "FROM hilt.measurements m JOIN hilt.runs r ON r.uuid = m.run_uuid "
      "WHERE m.verdict = 'marginal'");
  ASSERT_EQ(m.rows(), 1);
  EXPECT_EQ(m.get_text(0, 0), "dt_ge_s");
  EXPECT_EQ(m.get_double(0, 1), 3.5e-4);
  EXPECT_EQ(m.get_optional_double(0, 2), -1e-4);
  EXPECT_EQ(m.get_optional_double(0, 3), 1e-4);
  EXPECT_EQ(m.get_text(0, 4), "SN-EDGE");
  EXPECT_EQ(m.get_int64(0, 5), 1);
  // The fleet's history filters them as the station's does.
  FleetHistoryFilter filter;
  filter.marginal_only = true;
  const std::vector<FleetRunSummary> runs = fleet_history(c, filter);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].summary.unit_serial, "SN-EDGE");
  EXPECT_TRUE(runs[0].summary.marginal());
  // Measurement by measurement, as on the station (verdict 'marginal' included).
  EXPECT_EQ(central_rows(database_, a.store().station_uuid()), local_rows(a.store()));
  EXPECT_THROW(c.exec("UPDATE hilt.measurements SET verdict = 'so-so'"), FleetError);
}

TEST_F(Sync, BatchesArriveWithTheirSocketsAndUpgradeAVersion2Server) {
  {
    pg::Connection c = connect(database_);
    migrate_central_to(c, 2);
  }
  LocalStation a;
  const std::string batch = "01929d24-0000-7000-8000-00000000ba7c";
  a.add_run({.serial = "SN-ALONE"});
  for (const char* socket : {"A", "B", "C"})
    a.add_run({.serial = std::string("SN-") + socket, .batch_uuid = batch, .socket = socket});
  EXPECT_EQ(sync(a.store(), target_).uploaded, 4u);
  pg::Connection c = connect(database_);
  EXPECT_EQ(read_central_version(c), central_schema_version());
  EXPECT_EQ(central("SELECT count(*) FROM hilt.runs WHERE batch_uuid = '" + batch + "'"), 3);
  EXPECT_EQ(central("SELECT count(*) FROM hilt.runs WHERE batch_uuid IS NULL AND socket = ''"), 1);
  FleetHistoryFilter filter;
  filter.batch_uuid = batch.substr(0, 13);
  const std::vector<FleetRunSummary> runs = fleet_history(c, filter);
  ASSERT_EQ(runs.size(), 3u);
  std::set<std::string> sockets;
  for (const FleetRunSummary& r : runs) {
    EXPECT_EQ(r.summary.batch_uuid, batch);
    sockets.insert(r.summary.socket);
  }
  EXPECT_EQ(sockets, (std::set<std::string>{"A", "B", "C"}));
}

TEST_F(Sync, ANewerCentralSchemaIsRefusedAndNothingChangesEitherSide) {
  LocalStation a;
  a.add_run();
  {
    pg::Connection c = connect(database_);
    ensure_central_schema(c, SchemaUse::write);
    c.exec("INSERT INTO hilt.schema_version (version, applied_by) VALUES (99, 'a newer hilt')");
  }
  const std::string before = a.snapshot();
  try {
    sync(a.store(), target_);
    ADD_FAILURE() << "must fail";
  } catch (const FleetError& e) {
    EXPECT_THAT(e.what(), HasSubstr("central schema version 99 is newer than this hilt knows (" +
                                    std::to_string(central_schema_version()) + ")"));
  }
  EXPECT_EQ(a.snapshot(), before);
  EXPECT_EQ(central("SELECT count(*) FROM hilt.runs"), 0);
  EXPECT_EQ(central("SELECT count(*) FROM hilt.stations"), 0);
}

TEST_F(Sync, ARunTheServerRefusesDoesNotHoldBackTheOthers) {
  LocalStation a;
  for (int i = 0; i < 5; ++i) a.add_run();
  {
    db::sqlite::Database db(a.path(), SQLITE_OPEN_READWRITE);
    db.exec("UPDATE steps SET start_utc = 'yesterday-ish' WHERE run_id = 3");  // a hand edit
  }
  const SyncReport report = sync(a.store(), target_);
  EXPECT_EQ(report.uploaded, 4u);
  ASSERT_EQ(report.refused.size(), 1u);
  EXPECT_THAT(report.refused[0], HasSubstr("uploading run 3"));
  EXPECT_THAT(report.refused[0], HasSubstr("yesterday-ish"));
  EXPECT_EQ(report.pending, 1u);
  EXPECT_EQ(a.store().outbox(10), std::vector<db::RunId>{3});
  EXPECT_EQ(central("SELECT count(*) FROM hilt.runs"), 4);
  EXPECT_EQ(central("SELECT count(*) FROM hilt.runs WHERE station_run_id = 3"), 0);
  EXPECT_THAT(a.store().fleet_sync_status().last_error, HasSubstr("1 run(s) refused"));
}

TEST_F(Sync, TextThePostgresTextTypeCannotHoldArrivesReadable) {
  LocalStation a;
  const db::RunId run = a.add_run({.serial = std::string("SN-\0-nul", 8)});
  {
    db::sqlite::Database db(a.path(), SQLITE_OPEN_READWRITE);
    db.exec("UPDATE runs SET reason = CAST(X'6F6B20FF20' AS TEXT)");  // "ok \xff ": not UTF-8
  }
  ASSERT_EQ(sync(a.store(), target_).uploaded, 1u);
  pg::Connection c = connect(database_);
  const pg::Result r = c.exec("SELECT unit_serial, reason FROM hilt.runs");
  EXPECT_EQ(r.get_text(0, 0), "SN-\xEF\xBF\xBD-nul");
  EXPECT_EQ(r.get_text(0, 1), "ok \xEF\xBF\xBD ");
  // The station keeps its bytes.
  EXPECT_EQ(a.store().run(run).summary.unit_serial, std::string("SN-\0-nul", 8));
}

}  // namespace
}  // namespace hilt::fleet
