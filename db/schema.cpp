#include "db/schema.hpp"

#include <array>
#include <string>

namespace hilt::db {
namespace {

// Version 1: the first schema. Times are UTC ISO-8601 text ("2026-12-12T22:44:46.123Z"), which
// sorts in time order and works with SQLite's date functions. Never edit a released migration:
// add a new one.
constexpr std::string_view kSchemaV1 = R"sql(
CREATE TABLE stations (
  id            INTEGER PRIMARY KEY,
  name          TEXT NOT NULL,
  description   TEXT NOT NULL DEFAULT '',
  config_sha256 TEXT NOT NULL DEFAULT '',
  UNIQUE (name, config_sha256)
);
CREATE TABLE units (
  id            INTEGER PRIMARY KEY,
  serial_number TEXT NOT NULL UNIQUE,
  model         TEXT NOT NULL DEFAULT ''
);
CREATE TABLE procedures (
  id      INTEGER PRIMARY KEY,
  name    TEXT NOT NULL,
  version TEXT NOT NULL,
  sha256  TEXT NOT NULL,
  text    TEXT NOT NULL,
  UNIQUE (name, version, sha256)
);
CREATE TABLE runs (
  id               INTEGER PRIMARY KEY,
  unit_id          INTEGER NOT NULL REFERENCES units(id),
  station_id       INTEGER NOT NULL REFERENCES stations(id),
  procedure_id     INTEGER NOT NULL REFERENCES procedures(id),
  operator         TEXT NOT NULL DEFAULT '',
  software_version TEXT NOT NULL DEFAULT '',
  git_hash         TEXT NOT NULL DEFAULT '',
  host             TEXT NOT NULL DEFAULT '',
  pid              INTEGER NOT NULL DEFAULT 0,
  start_utc        TEXT NOT NULL,
  end_utc          TEXT,
  status           TEXT NOT NULL CHECK (status IN
                     ('running','passed','failed','aborted','error','interrupted')),
  reason           TEXT NOT NULL DEFAULT ''
);
CREATE TABLE steps (
  id        INTEGER PRIMARY KEY,
  run_id    INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  idx       INTEGER NOT NULL,
  name      TEXT NOT NULL,
  start_utc TEXT NOT NULL,
  end_utc   TEXT,
  status    TEXT NOT NULL CHECK (status IN
              ('running','passed','failed','done','skipped','aborted','error','interrupted')),
  message   TEXT NOT NULL DEFAULT '',
  UNIQUE (run_id, idx)
);
CREATE TABLE measurements (
  id           INTEGER PRIMARY KEY,
  run_id       INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  step_id      INTEGER NOT NULL REFERENCES steps(id) ON DELETE CASCADE,
  name         TEXT NOT NULL,
  value        REAL,
  unit         TEXT NOT NULL DEFAULT '',
  low_limit    REAL,
  high_limit   REAL,
  verdict      TEXT NOT NULL CHECK (verdict IN ('pass','fail','none')),
  recorded_utc TEXT NOT NULL
);
CREATE TABLE artifacts (
  id           INTEGER PRIMARY KEY,
  run_id       INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  kind         TEXT NOT NULL,
  path         TEXT NOT NULL,
  size_bytes   INTEGER NOT NULL,
  sha256       TEXT NOT NULL,
  recorded_utc TEXT NOT NULL
);
)sql";

// Version 2, on top of version 1:
//  - measurements: boolean limits (`expected`) and the standard error of estimates;
//  - runs: the writer's process start token (a reused pid is not mistaken for a live writer), and
//    verdict counts kept by triggers, so that `hilt history` over 100 000 runs reads one row per
//    run instead of counting millions of measurements;
//  - the indexes that history, show, export and the interrupted-run check need.
constexpr std::string_view kSchemaV2 = R"sql(
ALTER TABLE runs ADD COLUMN writer_token TEXT NOT NULL DEFAULT '';
ALTER TABLE runs ADD COLUMN pass_count INTEGER NOT NULL DEFAULT 0;
ALTER TABLE runs ADD COLUMN fail_count INTEGER NOT NULL DEFAULT 0;
ALTER TABLE runs ADD COLUMN none_count INTEGER NOT NULL DEFAULT 0;
ALTER TABLE measurements ADD COLUMN expected INTEGER CHECK (expected IN (0, 1));
ALTER TABLE measurements ADD COLUMN std_error REAL;
CREATE INDEX runs_by_start ON runs(start_utc, id);
CREATE INDEX runs_by_unit ON runs(unit_id, start_utc);
CREATE INDEX runs_running ON runs(status) WHERE status = 'running';
CREATE INDEX measurements_by_run ON measurements(run_id);
CREATE INDEX artifacts_by_run ON artifacts(run_id);
UPDATE runs SET
  pass_count = (SELECT COUNT(*) FROM measurements m WHERE m.run_id = runs.id AND m.verdict = 'pass'),
  fail_count = (SELECT COUNT(*) FROM measurements m WHERE m.run_id = runs.id AND m.verdict = 'fail'),
  none_count = (SELECT COUNT(*) FROM measurements m WHERE m.run_id = runs.id AND m.verdict = 'none');
CREATE TRIGGER measurements_count_insert AFTER INSERT ON measurements BEGIN
  UPDATE runs SET pass_count = pass_count + (NEW.verdict = 'pass'),
                  fail_count = fail_count + (NEW.verdict = 'fail'),
                  none_count = none_count + (NEW.verdict = 'none')
  WHERE id = NEW.run_id;
END;
CREATE TRIGGER measurements_count_delete AFTER DELETE ON measurements BEGIN
  UPDATE runs SET pass_count = pass_count - (OLD.verdict = 'pass'),
                  fail_count = fail_count - (OLD.verdict = 'fail'),
                  none_count = none_count - (OLD.verdict = 'none')
  WHERE id = OLD.run_id;
END;
CREATE TRIGGER measurements_count_update AFTER UPDATE OF run_id, verdict ON measurements BEGIN
  UPDATE runs SET pass_count = pass_count - (OLD.verdict = 'pass'),
                  fail_count = fail_count - (OLD.verdict = 'fail'),
                  none_count = none_count - (OLD.verdict = 'none')
  WHERE id = OLD.run_id;
  UPDATE runs SET pass_count = pass_count + (NEW.verdict = 'pass'),
                  fail_count = fail_count + (NEW.verdict = 'fail'),
                  none_count = none_count + (NEW.verdict = 'none')
  WHERE id = NEW.run_id;
END;
)sql";

// Version 3, on top of version 2:
//  - the verdict counts of a run are settled when it leaves 'running', not on every insert.
//    Updating the run's row in every measurement's commit added a page to each WAL commit and cut
//    the insert rate by a third (benchmark: 19 k/s -> 27 k/s without it). While a run is running
//    its counts stay 0 and readers count its measurements (few runs are running); once it ends
//    they are exact, and hand edits of a finished run's measurements keep them so;
//  - artifacts.complete: a capture is recorded when it opens (complete = 0) and completed when it
//    closes, so a killed run still names its raw data; the interrupted-run recovery records the
//    size and sha256 of what is on disk;
//  - runs_by_start becomes runs_history, covering every column `hilt history` reads, so the query
//    walks one index instead of looking up each run's row (78 -> 66 ms over 100 000 runs). With
//    the counts no longer updated per measurement, keeping it costs one index update per run.
constexpr std::string_view kSchemaV3 = R"sql(
ALTER TABLE artifacts ADD COLUMN complete INTEGER NOT NULL DEFAULT 1 CHECK (complete IN (0, 1));
DROP INDEX runs_by_start;
CREATE INDEX runs_history ON runs(start_utc, id, end_utc, unit_id, station_id, procedure_id,
                                  operator, status, reason, pass_count, fail_count, none_count);
DROP TRIGGER measurements_count_insert;
DROP TRIGGER measurements_count_delete;
DROP TRIGGER measurements_count_update;
UPDATE runs SET pass_count = 0, fail_count = 0, none_count = 0 WHERE status = 'running';
CREATE TRIGGER runs_counts_settle AFTER UPDATE OF status ON runs
  WHEN OLD.status = 'running' AND NEW.status <> 'running' BEGIN
  UPDATE runs SET
    pass_count = (SELECT COUNT(*) FROM measurements m WHERE m.run_id = NEW.id AND m.verdict = 'pass'),
    fail_count = (SELECT COUNT(*) FROM measurements m WHERE m.run_id = NEW.id AND m.verdict = 'fail'),
    none_count = (SELECT COUNT(*) FROM measurements m WHERE m.run_id = NEW.id AND m.verdict = 'none')
  WHERE id = NEW.id;
END;
CREATE TRIGGER measurements_count_insert AFTER INSERT ON measurements BEGIN
  UPDATE runs SET pass_count = pass_count + (NEW.verdict = 'pass'),
                  fail_count = fail_count + (NEW.verdict = 'fail'),
                  none_count = none_count + (NEW.verdict = 'none')
  WHERE id = NEW.run_id AND status <> 'running';
END;
CREATE TRIGGER measurements_count_delete AFTER DELETE ON measurements BEGIN
  UPDATE runs SET pass_count = pass_count - (OLD.verdict = 'pass'),
                  fail_count = fail_count - (OLD.verdict = 'fail'),
                  none_count = none_count - (OLD.verdict = 'none')
  WHERE id = OLD.run_id AND status <> 'running';
END;
CREATE TRIGGER measurements_count_update AFTER UPDATE OF run_id, verdict ON measurements BEGIN
  UPDATE runs SET pass_count = pass_count - (OLD.verdict = 'pass'),
                  fail_count = fail_count - (OLD.verdict = 'fail'),
                  none_count = none_count - (OLD.verdict = 'none')
  WHERE id = OLD.run_id AND status <> 'running';
  UPDATE runs SET pass_count = pass_count + (NEW.verdict = 'pass'),
                  fail_count = fail_count + (NEW.verdict = 'fail'),
                  none_count = none_count + (NEW.verdict = 'none')
  WHERE id = NEW.run_id AND status <> 'running';
END;
)sql";

// Version 4, on top of version 3: one migration for two issues.
// The operator's panel (docs/panel.md): who did what to a run and from
// where. A run started from the panel or the terminal gets a `start` event with the operator and
// the client (the browser's address, or "terminal"); each operator prompt answered and an abort
// asked for by an operator add one (run_events).
// Fleet results in a central PostgreSQL (docs/fleet.md):
//  - runs.uuid: a version-7 UUID (Unix milliseconds, then random bits) that names the run on
//    every server. New runs get it from hilt at begin_run; runs already in the file get one here,
//    from their start time and SQLite's randomblob(), so they sort with the others;
//  - station_identity: this database's station UUID (one row), made here;
//  - runs.fleet_synced_utc: when the central server acknowledged the run (NULL: not yet). The
//    outbox is every run that is not running and not acknowledged (runs_fleet_pending); an
//    artifact added to or completed in an acknowledged run (a report written later) puts the run
//    back in the outbox, and the upload adds what the server does not have yet;
//  - fleet_sync: the outcome of the last sync (for `hilt sync --status` and the panel).
constexpr std::string_view kSchemaV4 = R"sql(
CREATE TABLE run_events (
  id           INTEGER PRIMARY KEY,
  run_id       INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  kind         TEXT NOT NULL CHECK (kind IN ('start','prompt','abort')),
  actor        TEXT NOT NULL DEFAULT '',
  client       TEXT NOT NULL DEFAULT '',
  detail       TEXT NOT NULL DEFAULT '',
  recorded_utc TEXT NOT NULL
);
CREATE INDEX run_events_by_run ON run_events(run_id);
ALTER TABLE runs ADD COLUMN uuid TEXT NOT NULL DEFAULT '';
ALTER TABLE runs ADD COLUMN fleet_synced_utc TEXT;
UPDATE runs SET uuid =
     substr(printf('%012x', CAST((julianday(start_utc) - 2440587.5) * 86400000.0 + 0.5 AS INTEGER)), 1, 8)
  || '-' || substr(printf('%012x', CAST((julianday(start_utc) - 2440587.5) * 86400000.0 + 0.5 AS INTEGER)), 9, 4)
  || '-7' || substr(lower(hex(randomblob(2))), 1, 3)
  || '-' || substr('89ab', 1 + abs(random() % 4), 1) || substr(lower(hex(randomblob(2))), 1, 3)
  || '-' || lower(hex(randomblob(6)));
CREATE UNIQUE INDEX runs_uuid ON runs(uuid);
CREATE INDEX runs_fleet_pending ON runs(id) WHERE fleet_synced_utc IS NULL AND status <> 'running';
CREATE TABLE station_identity (
  id          INTEGER PRIMARY KEY CHECK (id = 1),
  uuid        TEXT NOT NULL,
  created_utc TEXT NOT NULL
);
INSERT INTO station_identity (id, uuid, created_utc) VALUES (1,
     substr(printf('%012x', CAST((julianday('now') - 2440587.5) * 86400000.0 AS INTEGER)), 1, 8)
  || '-' || substr(printf('%012x', CAST((julianday('now') - 2440587.5) * 86400000.0 AS INTEGER)), 9, 4)
  || '-7' || substr(lower(hex(randomblob(2))), 1, 3)
  || '-' || substr('89ab', 1 + abs(random() % 4), 1) || substr(lower(hex(randomblob(2))), 1, 3)
  || '-' || lower(hex(randomblob(6))),
  strftime('%Y-%m-%dT%H:%M:%fZ', 'now'));
CREATE TABLE fleet_sync (
  id               INTEGER PRIMARY KEY CHECK (id = 1),
  target           TEXT NOT NULL DEFAULT '',
  last_attempt_utc TEXT,
  last_success_utc TEXT,
  last_error       TEXT NOT NULL DEFAULT '',
  last_error_utc   TEXT,
  last_uploaded    INTEGER NOT NULL DEFAULT 0
);
INSERT INTO fleet_sync (id) VALUES (1);
CREATE TRIGGER artifacts_insert_resync AFTER INSERT ON artifacts BEGIN
  UPDATE runs SET fleet_synced_utc = NULL WHERE id = NEW.run_id AND fleet_synced_utc IS NOT NULL;
END;
CREATE TRIGGER artifacts_update_resync AFTER UPDATE ON artifacts BEGIN
  UPDATE runs SET fleet_synced_utc = NULL WHERE id = NEW.run_id AND fleet_synced_utc IS NOT NULL;
END;
)sql";

// Version 5, on top of version 4: marginal results (docs/procedures.md, "Marginal results").
//  - measurements: the verdict 'marginal' (inside the pass band, outside the limit's marginal
//    band: it passes, flagged) and the band itself, marginal_low and marginal_high. SQLite cannot
//    change a CHECK constraint in place, so the table is rebuilt (same ids, same rows; nothing
//    references a measurement) with its index and the triggers that count verdicts;
//  - runs.marginal_count, settled with the other counts when a run ends (0 for the runs already
//    recorded: they had no marginal bands), and runs_history rebuilt to cover it too.
constexpr std::string_view kSchemaV5 = R"sql(
DROP TRIGGER runs_counts_settle;
DROP TRIGGER measurements_count_insert;
DROP TRIGGER measurements_count_delete;
DROP TRIGGER measurements_count_update;
CREATE TABLE measurements_v5 (
  id            INTEGER PRIMARY KEY,
  run_id        INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  step_id       INTEGER NOT NULL REFERENCES steps(id) ON DELETE CASCADE,
  name          TEXT NOT NULL,
  value         REAL,
  unit          TEXT NOT NULL DEFAULT '',
  low_limit     REAL,
  high_limit    REAL,
  verdict       TEXT NOT NULL CHECK (verdict IN ('pass','fail','none','marginal')),
  recorded_utc  TEXT NOT NULL,
  expected      INTEGER CHECK (expected IN (0, 1)),
  std_error     REAL,
  marginal_low  REAL,
  marginal_high REAL
);
INSERT INTO measurements_v5 (id, run_id, step_id, name, value, unit, low_limit, high_limit,
                             verdict, recorded_utc, expected, std_error)
  SELECT id, run_id, step_id, name, value, unit, low_limit, high_limit, verdict, recorded_utc,
         expected, std_error FROM measurements;
DROP TABLE measurements;
ALTER TABLE measurements_v5 RENAME TO measurements;
CREATE INDEX measurements_by_run ON measurements(run_id);
ALTER TABLE runs ADD COLUMN marginal_count INTEGER NOT NULL DEFAULT 0;
DROP INDEX runs_history;
CREATE INDEX runs_history ON runs(start_utc, id, end_utc, unit_id, station_id, procedure_id,
                                  operator, status, reason, pass_count, fail_count, none_count,
                                  marginal_count);
CREATE TRIGGER runs_counts_settle AFTER UPDATE OF status ON runs
  WHEN OLD.status = 'running' AND NEW.status <> 'running' BEGIN
  UPDATE runs SET
    pass_count = (SELECT COUNT(*) FROM measurements m WHERE m.run_id = NEW.id AND m.verdict = 'pass'),
    fail_count = (SELECT COUNT(*) FROM measurements m WHERE m.run_id = NEW.id AND m.verdict = 'fail'),
    none_count = (SELECT COUNT(*) FROM measurements m WHERE m.run_id = NEW.id AND m.verdict = 'none'),
    marginal_count = (SELECT COUNT(*) FROM measurements m
                      WHERE m.run_id = NEW.id AND m.verdict = 'marginal')
  WHERE id = NEW.id;
END;
CREATE TRIGGER measurements_count_insert AFTER INSERT ON measurements BEGIN
  UPDATE runs SET pass_count = pass_count + (NEW.verdict = 'pass'),
                  fail_count = fail_count + (NEW.verdict = 'fail'),
                  none_count = none_count + (NEW.verdict = 'none'),
                  marginal_count = marginal_count + (NEW.verdict = 'marginal')
  WHERE id = NEW.run_id AND status <> 'running';
END;
CREATE TRIGGER measurements_count_delete AFTER DELETE ON measurements BEGIN
  UPDATE runs SET pass_count = pass_count - (OLD.verdict = 'pass'),
                  fail_count = fail_count - (OLD.verdict = 'fail'),
                  none_count = none_count - (OLD.verdict = 'none'),
                  marginal_count = marginal_count - (OLD.verdict = 'marginal')
  WHERE id = OLD.run_id AND status <> 'running';
END;
CREATE TRIGGER measurements_count_update AFTER UPDATE OF run_id, verdict ON measurements BEGIN
  UPDATE runs SET pass_count = pass_count - (OLD.verdict = 'pass'),
                  fail_count = fail_count - (OLD.verdict = 'fail'),
                  none_count = none_count - (OLD.verdict = 'none'),
                  marginal_count = marginal_count - (OLD.verdict = 'marginal')
  WHERE id = OLD.run_id AND status <> 'running';
  UPDATE runs SET pass_count = pass_count + (NEW.verdict = 'pass'),
                  fail_count = fail_count + (NEW.verdict = 'fail'),
                  none_count = none_count + (NEW.verdict = 'none'),
                  marginal_count = marginal_count + (NEW.verdict = 'marginal')
  WHERE id = NEW.run_id AND status <> 'running';
END;
)sql";

// Version 6, on top of version 5: batches (docs/batch.md). Several units tested together on one
// table: each unit has its own run, and the runs of one table session share a batch UUID (a
// version-7 UUID; NULL: a run on its own, as every run before this version) and record the
// fixture's socket the unit stood in ('' for a run on its own). runs_history is rebuilt to cover
// them, so `hilt history` still reads the runs table's index only.
constexpr std::string_view kSchemaV6 = R"sql(
ALTER TABLE runs ADD COLUMN batch_uuid TEXT;
ALTER TABLE runs ADD COLUMN socket TEXT NOT NULL DEFAULT '';
CREATE INDEX runs_by_batch ON runs(batch_uuid, socket) WHERE batch_uuid IS NOT NULL;
DROP INDEX runs_history;
CREATE INDEX runs_history ON runs(start_utc, id, end_utc, unit_id, station_id, procedure_id,
                                  operator, status, reason, pass_count, fail_count, none_count,
                                  marginal_count, batch_uuid, socket);
)sql";

constexpr std::array<std::string_view, 6> kMigrations = {kSchemaV1, kSchemaV2, kSchemaV3,
                                                         kSchemaV4, kSchemaV5, kSchemaV6};

std::filesystem::path free_backup_path(const std::filesystem::path& db_path, int version) {
  const std::string base = db_path.string() + ".v" + std::to_string(version);
  std::filesystem::path candidate = base + ".bak";
  for (int n = 2; std::filesystem::exists(candidate); ++n) {
    candidate = base + "-" + std::to_string(n) + ".bak";
  }
  return candidate;
}

void apply(sqlite::Database& db, int from, int to) {
  for (int v = from; v < to; ++v) db.exec(kMigrations[static_cast<std::size_t>(v)]);
  // PRAGMA does not take parameters; `to` is an int from this program, not input.
  db.exec("PRAGMA user_version = " + std::to_string(to));
}

}  // namespace

std::span<const std::string_view> migrations() noexcept { return kMigrations; }

int schema_version() noexcept { return static_cast<int>(kMigrations.size()); }

int read_user_version(sqlite::Database& db) {
  sqlite::Statement query(db, "PRAGMA user_version");
  query.step();
  return query.get_int(0);
}

MigrationResult migrate(sqlite::Database& db, bool allow_migration) {
  const int target = schema_version();
  MigrationResult result;
  result.from = read_user_version(db);
  result.to = result.from;
  auto refuse_newer = [&](int found) {
    throw DbError("database " + db.path().string() + ": schema version " + std::to_string(found) +
                  " is newer than this hilt knows (" + std::to_string(target) +
                  "); use a newer hilt. The file was left unchanged");
  };
  if (result.from > target) refuse_newer(result.from);
  if (result.from == target) return result;
  if (!allow_migration) {
    throw DbError("database " + db.path().string() + ": schema version " +
                  std::to_string(result.from) + " is older than " + std::to_string(target) +
                  "; run `hilt db migrate` (a backup is written first)");
  }
  if (result.from > 0) {
    // Outside the transaction: VACUUM INTO cannot run inside one. It reads a consistent snapshot.
    result.backup = free_backup_path(db.path(), result.from);
    sqlite::Statement backup(db, "VACUUM INTO ?");
    backup.bind(1, result.backup->string());
    backup.run();
  }
  sqlite::Transaction transaction(db);
  // Another process may have migrated between our read and our lock: read again under the lock.
  const int locked_version = read_user_version(db);
  if (locked_version > target) refuse_newer(locked_version);
  if (locked_version < target) apply(db, locked_version, target);
  transaction.commit();
  result.to = target;
  return result;
}

void migrate_to(sqlite::Database& db, int target) {
  sqlite::Transaction transaction(db);
  apply(db, read_user_version(db), target);
  transaction.commit();
}

}  // namespace hilt::db
