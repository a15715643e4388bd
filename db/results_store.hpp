#pragma once
// The results database of hilt: one SQLite file (WAL) holding stations, units, procedures, runs,
// steps, measurements and artifacts. Every write is its own committed transaction, so a process
// killed in the middle of a run loses nothing that a call here has returned from.
//
// Typical use by the harness (see docs/database.md):
//   auto store = hilt::db::ResultsStore::open(path);
//   RunId run = store.begin_run({.unit = store.upsert_unit(unit), .station = ..., ...});
//   StepId step = store.begin_step(run, 0, "attitude ENU");
//   store.add_measurement(run, step, {.name = "dt_ge", .value = 3.5e-4, .unit = "s", ...});
//   store.finish_step(step, StepStatus::kPassed, "");
//   store.finish_run(run, RunStatus::kPassed, "");
// Errors throw hilt::db::DbError (a hilt::Error) whose message names the database file.
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.hpp"
#include "db/db_error.hpp"
#include "db/records.hpp"
#include "db/trend.hpp"
#include "db/utc_time.hpp"  // utc_now, normalize_utc

namespace hilt::db {

// synchronous=NORMAL in WAL: a committed transaction survives a killed process; an OS crash or
// power loss may lose the last few commits (never corrupts). FULL also survives power loss at the
// cost of an fsync per commit. hilt's default is NORMAL; see docs/database.md for the figures.
enum class Durability { normal, full };

struct OpenOptions {
  bool create_if_missing = true;    // false for read-only commands (history, show, export)
  bool migrate = true;              // migrate an older schema (backup first); false: error instead
  bool recover_interrupted = true;  // mark runs of dead writers `interrupted` at open
  Durability durability = Durability::normal;
  int busy_timeout_ms = 5000;  // how long a write waits for another connection's lock
};

// What open() found and did; for the CLI to tell the user.
struct OpenReport {
  int version_found = 0;  // 0: a new file
  int version_now = 0;
  std::optional<std::filesystem::path> backup{};  // written before a migration
  std::vector<RunId> interrupted_runs{};          // marked interrupted by this open
};

// The schema version this program writes and reads.
int schema_version() noexcept;

class ResultsStore {
 public:
  // Opens (or creates) the database; migrates an older schema after a backup; refuses a newer one
  // and any file that is not a readable SQLite database, leaving it untouched.
  static ResultsStore open(const std::filesystem::path& path, const OpenOptions& options = {});

  ResultsStore(ResultsStore&&) noexcept;
  ResultsStore& operator=(ResultsStore&&) noexcept;
  ~ResultsStore();

  const std::filesystem::path& path() const noexcept;
  const OpenReport& open_report() const noexcept;

  // ---- Writes: each call is one committed transaction ----
  StationId upsert_station(const Station& station);
  UnitId upsert_unit(const Unit& unit);
  ProcedureId upsert_procedure(const Procedure& procedure);

  // Inserts the run as `running` with this process's pid and host, before any motion.
  RunId begin_run(const RunStart& start);
  // index: position of the step in the procedure (unique per run). Empty start_utc: now.
  StepId begin_step(RunId run, int index, std::string_view name, std::string_view start_utc = {});
  void finish_step(StepId step, StepStatus status, std::string_view message,
                   std::string_view end_utc = {});
  // The step must belong to the run.
  MeasurementId add_measurement(RunId run, StepId step, const Measurement& measurement);
  ArtifactId add_artifact(RunId run, const Artifact& artifact);
  // A file that is being written (a capture): recorded at once, incomplete, so that a killed run
  // still names it; finish_artifact records its final size and sha256.
  ArtifactId begin_artifact(RunId run, std::string_view kind, std::string_view path);
  void finish_artifact(ArtifactId artifact, std::int64_t size_bytes, std::string_view sha256);
  // Who started, answered a prompt or aborted, and from where (RunEvent); the run must exist.
  void add_run_event(RunId run, const RunEvent& event);
  // status must not be `running`. Empty end_utc: now.
  void finish_run(RunId run, RunStatus status, std::string_view reason,
                  std::string_view end_utc = {});

  // ---- Queries ----
  // Newest first (by start time, then id).
  std::vector<RunSummary> history(const HistoryFilter& filter = {}) const;
  // The same rows streamed to `sink` (one RunSummary object reused), for long listings.
  void for_each_run(const HistoryFilter& filter,
                    const std::function<void(const RunSummary&)>& sink) const;
  // Throws RunNotFound for an unknown id.
  RunRecord run(RunId run) const;
  // Streams the flat measurement table ordered by run start, run, step index, measurement id.
  void export_rows(const ExportFilter& filter,
                   const std::function<void(const ExportRow&)>& sink) const;

  // One measurement's values (NaN left out) over the runs in time order, for `hilt trend`.
  std::vector<TrendPoint> trend_points(const TrendFilter& filter) const;
  // Every measurement name in the database, sorted (to name them when a trend finds none).
  std::vector<std::string> measurement_names() const;

  // Marks runs of dead writers interrupted (also done at open); returns the runs it marked.
  std::vector<RunId> recover_interrupted_runs();

  // ---- Fleet replication (the uploader is hilt::fleet; see docs/fleet.md) ----
  // This database's station UUID (made when the file was created or migrated to version 4).
  std::string station_uuid() const;
  // Up to `limit` runs that have ended and that the fleet server has not acknowledged, in id
  // order, after run `after`. Running runs are never in it.
  std::vector<RunId> outbox(std::size_t limit, RunId after = 0) const;
  // The procedure a run ran with, text included.
  Procedure procedure_of(RunId run) const;
  // Records the server's acknowledgement of these runs (one transaction).
  void acknowledge_synced(const std::vector<RunId>& runs, std::string_view acknowledged_utc = {});
  // Records the outcome of a sync attempt: an empty error is a success. `target` names the
  // server without a password; `uploaded` counts the runs the server acknowledged in it.
  void record_sync_attempt(std::string_view target, std::string_view error, std::int64_t uploaded);
  FleetSyncStatus fleet_sync_status() const;

 private:
  struct Impl;
  explicit ResultsStore(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Opens a database that must already exist (history, show, export): a missing file is an error
// naming it, not a new empty database.
ResultsStore open_existing(const std::filesystem::path& path);

// `hilt db check`: PRAGMA integrity_check and foreign_key_check on an existing file, without
// migrating or writing. ok is true only when both are clean.
struct CheckResult {
  bool ok = false;
  int version = 0;
  std::vector<std::string> problems{};  // integrity_check / foreign_key_check lines, version issues
};
CheckResult check_database(const std::filesystem::path& path);

}  // namespace hilt::db
