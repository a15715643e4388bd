#pragma once
// Plain data that goes in and out of the results store. No SQLite types here: the harness and the
// procedures see only these structs and the ids the store hands back.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/measurement.hpp"
#include "core/verdict.hpp"

namespace hilt::db {

using StationId = std::int64_t;
using UnitId = std::int64_t;
using ProcedureId = std::int64_t;
using RunId = std::int64_t;
using StepId = std::int64_t;
using MeasurementId = std::int64_t;
using ArtifactId = std::int64_t;

// Verdicts and statuses are hilt::Verdict, hilt::StepStatus and hilt::RunStatus (core/verdict.hpp),
// stored as their text.

// A station as its station file describes it. (name, config_sha256) is unique: editing the station
// file makes a new station row, so each run points at the exact configuration it ran with.
struct Station {
  std::string name{};
  std::string description{};
  std::string config_sha256{};
};

// A unit under test, by serial number (unique). The model is updated when it changes.
struct Unit {
  std::string serial_number{};
  std::string model{};
};

// A procedure file: (name, version, sha256) is unique; the full text is kept for traceability.
struct Procedure {
  std::string name{};
  std::string version{};
  std::string sha256{};
  std::string text{};
};

// Everything known about a run before the first motion. Times are UTC ISO-8601 strings
// ("2026-12-12T22:44:46.123Z"); an empty start_utc means "now".
struct RunStart {
  UnitId unit = 0;
  StationId station = 0;
  ProcedureId procedure = 0;
  std::string operator_name{};
  std::string software_version{};
  std::string git_hash{};
  std::string start_utc{};
  // A unit of a batch (several units on one table, one run each): the batch's UUID and the
  // fixture's socket it stands in. Both empty: a run on its own.
  std::string batch_uuid{};
  std::string socket{};
};

// A measurement is hilt::Measurement (core/measurement.hpp), judged by hilt::judge.

// A file a run produced (a capture, the report), with its size and hash at the time of recording.
struct Artifact {
  // to_string(ArtifactKind::...) for the kinds hilt writes (core/artifact_kind.hpp)
  std::string kind{};
  std::string path{};
  std::int64_t size_bytes = 0;
  std::string sha256{};
  // false while the file is being written, and for good when its writer died first (size and
  // sha256 are then those found on disk at the interrupted-run recovery).
  bool complete = true;
};

// Who did something to a run, and from where (schema version 4). kind: "start" (the operator who
// started it), "prompt" (an operator prompt answered; detail: the prompt and the answer), "abort"
// (an operator's abort; detail: the reason recorded with the run).
struct RunEvent {
  std::string kind{};
  std::string actor{};   // the operator's name
  std::string client{};  // "terminal", or the panel client's address ("127.0.0.1:51234")
  std::string detail{};
};

// ---- Query results ----

// One line of `hilt history`.
struct RunSummary {
  RunId id = 0;
  std::string start_utc{};
  std::string end_utc{};  // empty while running
  std::string unit_serial{};
  std::string unit_model{};
  std::string station_name{};
  std::string procedure_name{};
  std::string procedure_version{};
  std::string operator_name{};
  RunStatus status = RunStatus::kRunning;
  std::string reason{};
  int pass_count = 0;  // measurements by verdict
  int fail_count = 0;
  int none_count = 0;
  int marginal_count = 0;    // they pass too, flagged (schema version 5)
  std::string batch_uuid{};  // the batch the run belongs to (schema version 6); empty: none
  std::string socket{};      // the fixture's socket of its unit in that batch
  // A passed run with a marginal measurement: PASS, marked marginal.
  bool marginal() const noexcept { return status == RunStatus::kPassed && marginal_count > 0; }
};

struct MeasurementRecord {
  MeasurementId id = 0;
  StepId step = 0;
  Measurement measurement{};
  std::string recorded_utc{};
};

struct StepRecord {
  StepId id = 0;
  int index = 0;
  std::string name{};
  std::string start_utc{};
  std::string end_utc{};  // empty while running or when interrupted
  StepStatus status = StepStatus::kRunning;
  std::string message{};
  std::vector<MeasurementRecord> measurements{};
};

struct RunEventRecord {
  std::int64_t id = 0;
  RunEvent event{};
  std::string recorded_utc{};
};

struct ArtifactRecord {
  ArtifactId id = 0;
  Artifact artifact{};
  std::string recorded_utc{};
};

// Everything `hilt show` prints: the summary, the traceability block, steps and artifacts.
struct RunRecord {
  RunSummary summary{};
  std::string uuid{};              // the run's UUID (version 7), its name on the fleet server
  std::string fleet_synced_utc{};  // when the fleet server acknowledged it; empty: not (yet)
  std::string software_version{};
  std::string git_hash{};
  std::string host{};
  std::int64_t pid = 0;
  std::string station_description{};
  std::string station_config_sha256{};
  std::string procedure_sha256{};
  std::vector<StepRecord> steps{};
  std::vector<ArtifactRecord> artifacts{};
  std::vector<RunEventRecord> events{};  // in the order they happened
  std::vector<RunSummary> batch{};       // every run of its batch (itself too), by socket
};

// Filters of `hilt history`; all optional. since_utc is an ISO-8601 date or date-time (UTC).
struct HistoryFilter {
  std::optional<std::string> unit_serial{};
  std::optional<RunStatus> status{};
  std::optional<std::string> since_utc{};
  std::optional<std::string> before_utc{};    // runs that started before this (exclusive)
  std::optional<std::string> station_name{};  // runs of this station (any of its configurations)
  bool marginal_only = false;                 // passed runs with a marginal measurement
  std::optional<std::string> batch_uuid{};    // the runs of one batch (its UUID or a prefix)
  std::size_t limit = 0;                      // 0: all runs
};

// One row of `hilt export`: a measurement with the context a spreadsheet or SPC tool needs.
struct ExportRow {
  RunId run = 0;
  std::string unit_serial{};
  std::string station_name{};
  std::string procedure_name{};
  std::string procedure_version{};
  std::string run_start_utc{};
  RunStatus run_status = RunStatus::kRunning;
  int step_index = 0;
  std::string step_name{};
  Measurement measurement{};
};

struct ExportFilter {
  std::optional<std::string> since_utc{};
  // The panel's history filters (any may be absent): runs before this time, of this unit, with
  // this status, of this station.
  std::optional<std::string> before_utc{};
  std::optional<std::string> unit_serial{};
  std::optional<RunStatus> status{};
  std::optional<std::string> station_name{};
};

// ---- Fleet replication: the outbox of runs for the central server ----

// What the station's database knows of its replication (`hilt sync --status`, the panel).
struct FleetSyncStatus {
  std::string station_uuid{};
  std::size_t pending = 0;           // runs that ended and are not acknowledged by the server
  std::string oldest_pending_utc{};  // start of the oldest of them; empty when none
  std::string target{};              // the server of the last attempt, without any password
  std::string last_attempt_utc{};    // empty: never tried
  std::string last_success_utc{};    // empty: never succeeded
  std::string last_error{};          // of the last failed attempt (kept after a later success)
  std::string last_error_utc{};
  std::int64_t last_uploaded = 0;  // runs the last attempt sent (and the server acknowledged)
  bool last_attempt_ok() const {
    return !last_attempt_utc.empty() && last_attempt_utc == last_success_utc;
  }
};

}  // namespace hilt::db
