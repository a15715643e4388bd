#include "db/fleet/central_schema.hpp"

#include <array>
#include <string>

#include "core/version.hpp"

namespace hilt::fleet {
namespace {

// Version 1: stations, procedures, runs, steps, measurements, artifacts. Runs are named by their
// UUID (made on the station); the children are keyed by it with their place in the run, so an
// upload is INSERT ... ON CONFLICT DO NOTHING all through and a re-upload changes nothing.
// Times are timestamptz. A run keeps the station's own times (start_utc, end_utc, and the steps'
// and measurements' times) and, for ordering across stations, start_at: its start on the
// server's time scale (start_utc + clock_offset_s, the station clock's error measured at upload).
constexpr std::string_view kCentralV1 = R"sql(
CREATE SCHEMA IF NOT EXISTS hilt;
CREATE TABLE hilt.schema_version (
  version    integer PRIMARY KEY,
  applied_at timestamptz NOT NULL DEFAULT now(),
  applied_by text NOT NULL DEFAULT ''
);
CREATE TABLE hilt.stations (
  uuid           uuid PRIMARY KEY,
  name           text NOT NULL,
  host           text NOT NULL DEFAULT '',
  hilt_version   text NOT NULL DEFAULT '',
  first_sync_at  timestamptz NOT NULL DEFAULT now(),
  last_sync_at   timestamptz NOT NULL DEFAULT now(),
  clock_offset_s double precision NOT NULL DEFAULT 0
);
CREATE TABLE hilt.procedures (
  id      bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  name    text NOT NULL,
  version text NOT NULL,
  sha256  text NOT NULL,
  text    text NOT NULL,
  UNIQUE (name, version, sha256)
);
CREATE TABLE hilt.runs (
  uuid                  uuid PRIMARY KEY,
  station_uuid          uuid NOT NULL REFERENCES hilt.stations(uuid),
  station_run_id        bigint NOT NULL,
  station_name          text NOT NULL,
  station_description   text NOT NULL,
  station_config_sha256 text NOT NULL,
  unit_serial           text NOT NULL,
  unit_model            text NOT NULL,
  procedure_id          bigint NOT NULL REFERENCES hilt.procedures(id),
  operator              text NOT NULL,
  software_version      text NOT NULL,
  git_hash              text NOT NULL,
  host                  text NOT NULL,
  pid                   bigint NOT NULL,
  start_utc             timestamptz NOT NULL,
  end_utc               timestamptz,
  clock_offset_s        double precision NOT NULL,
  start_at              timestamptz NOT NULL,
  received_at           timestamptz NOT NULL DEFAULT now(),
  status                text NOT NULL
                          CHECK (status IN ('passed','failed','aborted','error','interrupted')),
  reason                text NOT NULL,
  pass_count            integer NOT NULL,
  fail_count            integer NOT NULL,
  none_count            integer NOT NULL
);
CREATE INDEX runs_by_start ON hilt.runs (start_at, uuid);
CREATE INDEX runs_by_unit ON hilt.runs (unit_serial, start_at);
CREATE INDEX runs_by_station ON hilt.runs (station_uuid, station_run_id);
CREATE INDEX runs_by_station_name ON hilt.runs (station_name, start_at);
CREATE INDEX runs_by_model ON hilt.runs (unit_model, start_at);
CREATE TABLE hilt.steps (
  run_uuid  uuid NOT NULL REFERENCES hilt.runs(uuid),
  idx       integer NOT NULL,
  name      text NOT NULL,
  start_utc timestamptz NOT NULL,
  end_utc   timestamptz,
  status    text NOT NULL,
  message   text NOT NULL,
  PRIMARY KEY (run_uuid, idx)
);
CREATE TABLE hilt.measurements (
  run_uuid     uuid NOT NULL,
  local_id     bigint NOT NULL,
  step_idx     integer NOT NULL,
  step_name    text NOT NULL,
  start_at     timestamptz NOT NULL,
  station_name text NOT NULL,
  unit_serial  text NOT NULL,
  unit_model   text NOT NULL,
  station_run_id bigint NOT NULL,
  name         text NOT NULL,
  value        double precision,
  unit         text NOT NULL,
  low_limit    double precision,
  high_limit   double precision,
  expected     boolean,
  std_error    double precision,
  verdict      text NOT NULL CHECK (verdict IN ('pass','fail','none')),
  recorded_utc timestamptz NOT NULL,
  -- (run_uuid, step_idx) is its step in hilt.steps, written in the same transaction; not a
  -- FOREIGN KEY: a trigger check per measurement (40 a run) slows the upload.
  PRIMARY KEY (run_uuid, local_id)
);
-- The trend's index (a measurement in one step over the runs in time order): the query reads these
-- entries only, in order (an index-only scan: no join, no sort). step_name, start_at and the
-- run's station_name, unit_serial, unit_model and station_run_id are copies kept here for it
-- (a run never changes).
CREATE INDEX measurements_trend ON hilt.measurements (name, step_name, start_at, run_uuid, local_id)
  INCLUDE (value, unit, low_limit, high_limit, verdict, station_name, unit_serial, unit_model,
           station_run_id);
CREATE TABLE hilt.artifacts (
  run_uuid     uuid NOT NULL REFERENCES hilt.runs(uuid),
  local_id     bigint NOT NULL,
  kind         text NOT NULL,
  path         text NOT NULL,
  size_bytes   bigint NOT NULL,
  sha256       text NOT NULL,
  complete     boolean NOT NULL,
  recorded_utc timestamptz NOT NULL,
  PRIMARY KEY (run_uuid, local_id)
);
)sql";

// Version 2: marginal results (docs/procedures.md, "Marginal results"), as the station's schema
// version 5: the verdict 'marginal', the limit's marginal band, and the run's count of marginal
// measurements (0 for runs uploaded before, and for runs an older hilt uploads: they have none).
constexpr std::string_view kCentralV2 = R"sql(
ALTER TABLE hilt.measurements DROP CONSTRAINT measurements_verdict_check;
ALTER TABLE hilt.measurements ADD CONSTRAINT measurements_verdict_check
  CHECK (verdict IN ('pass','fail','none','marginal'));
ALTER TABLE hilt.measurements ADD COLUMN marginal_low double precision,
                              ADD COLUMN marginal_high double precision;
ALTER TABLE hilt.runs ADD COLUMN marginal_count integer NOT NULL DEFAULT 0;
)sql";

// Version 3: batches (docs/batch.md), as the station's schema version 6: the batch a run belongs to
// (NULL: a run on its own, and every run an older hilt uploads) and its unit's socket.
constexpr std::string_view kCentralV3 = R"sql(
ALTER TABLE hilt.runs ADD COLUMN batch_uuid uuid, ADD COLUMN socket text NOT NULL DEFAULT '';
CREATE INDEX runs_by_batch ON hilt.runs (batch_uuid, socket) WHERE batch_uuid IS NOT NULL;
)sql";

constexpr std::array<std::string_view, 3> kCentralMigrations = {kCentralV1, kCentralV2, kCentralV3};

// One lock id for every hilt migrating a server ("hilt" in ASCII).
constexpr const char* kMigrationLock = "SELECT pg_advisory_xact_lock(1751741556)";

std::string newer_message(const pg::Connection& connection, int found) {
  return "fleet server " + connection.display() + ": central schema version " +
         std::to_string(found) + " is newer than this hilt knows (" +
         std::to_string(central_schema_version()) +
         "); upgrade hilt on this station. Nothing was changed, here or there";
}

void apply(pg::Connection& connection, int from, int to) {
  for (int v = from; v < to; ++v) {
    connection.exec(std::string(kCentralMigrations[static_cast<std::size_t>(v)]), {},
                    "central schema migration " + std::to_string(v + 1));
    connection.exec(
        "INSERT INTO hilt.schema_version (version, applied_by) VALUES ($1, $2)",
        {std::to_string(v + 1), "hilt " + std::string(kVersion) + " (" + kGitHash + ")"},
        "recording the central schema version");
  }
}

}  // namespace

int central_schema_version() noexcept { return static_cast<int>(kCentralMigrations.size()); }

std::span<const std::string_view> central_migrations() noexcept { return kCentralMigrations; }

int read_central_version(pg::Connection& connection) {
  // From pg_class itself, not to_regclass(): a name looked up earlier in this session may still be
  // cached as missing after another session created it.
  const pg::Result exists = connection.exec(
      "SELECT EXISTS (SELECT 1 FROM pg_catalog.pg_class c JOIN pg_catalog.pg_namespace n ON "
      "n.oid = c.relnamespace WHERE n.nspname = 'hilt' AND c.relname = 'schema_version')",
      {}, "reading the schema version");
  if (exists.text(0, 0) != "t") return 0;
  return static_cast<int>(connection
                              .exec("SELECT COALESCE(max(version), 0) FROM hilt.schema_version", {},
                                    "reading the schema version")
                              .get_int64(0, 0));
}

void ensure_central_schema(pg::Connection& connection, SchemaUse use) {
  const int target = central_schema_version();
  const int found = read_central_version(connection);
  if (found > target) throw FleetError(newer_message(connection, found), "", false);
  if (found == target) return;
  if (use == SchemaUse::read) {
    throw FleetError("fleet server " + connection.display() +
                         (found == 0 ? ": no hilt results there yet (no station has synced)"
                                     : ": central schema version " + std::to_string(found) +
                                           " is older than this hilt's (" + std::to_string(target) +
                                           "); a `hilt sync` from this hilt upgrades it"),
                     "", false);
  }
  pg::Transaction transaction(connection);
  connection.exec(kMigrationLock, {}, "locking the central schema for migration");
  // Another station may have migrated while we waited for the lock: read again under it.
  const int locked = read_central_version(connection);
  if (locked > target) throw FleetError(newer_message(connection, locked), "", false);
  if (locked < target) apply(connection, locked, target);
  transaction.commit();
}

void migrate_central_to(pg::Connection& connection, int target) {
  pg::Transaction transaction(connection);
  connection.exec(kMigrationLock);
  apply(connection, read_central_version(connection), target);
  transaction.commit();
}

}  // namespace hilt::fleet
