// ResultsStore's writes: each call is one committed transaction (its own statement in autocommit).
#include "db/results_store.hpp"
#include "db/results_store_impl.hpp"
#include "db/utc_time.hpp"
#include "db/uuid.hpp"

namespace hilt::db {
namespace {

std::string or_now(std::string_view utc) { return utc.empty() ? utc_now() : std::string(utc); }

}  // namespace

StationId ResultsStore::upsert_station(const Station& station) {
  Lease q(impl_->cached(
      "INSERT INTO stations (name, description, config_sha256) VALUES (?, ?, ?) "
      "ON CONFLICT (name, config_sha256) DO UPDATE SET description = excluded.description "
      "RETURNING id"));
  q->bind(1, station.name).bind(2, station.description).bind(3, station.config_sha256);
  q->step();
  const StationId id = q->get_int64(0);
  q->run();
  return id;
}

UnitId ResultsStore::upsert_unit(const Unit& unit) {
  Lease q(impl_->cached(
      "INSERT INTO units (serial_number, model) VALUES (?, ?) "
      "ON CONFLICT (serial_number) DO UPDATE SET model = excluded.model RETURNING id"));
  q->bind(1, unit.serial_number).bind(2, unit.model);
  q->step();
  const UnitId id = q->get_int64(0);
  q->run();
  return id;
}

ProcedureId ResultsStore::upsert_procedure(const Procedure& procedure) {
  Lease q(impl_->cached(
      "INSERT INTO procedures (name, version, sha256, text) VALUES (?, ?, ?, ?) "
      "ON CONFLICT (name, version, sha256) DO UPDATE SET text = excluded.text RETURNING id"));
  q->bind(1, procedure.name).bind(2, procedure.version).bind(3, procedure.sha256);
  q->bind(4, procedure.text);
  q->step();
  const ProcedureId id = q->get_int64(0);
  q->run();
  return id;
}

RunId ResultsStore::begin_run(const RunStart& start) {
  Lease q(impl_->cached(
      "INSERT INTO runs (unit_id, station_id, procedure_id, operator, software_version, git_hash, "
      "host, pid, writer_token, start_utc, uuid, batch_uuid, socket, status) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, NULLIF(?, ''), ?, 'running')"));
  const ProcessIdentity& self = impl_->self;
  q->bind(1, start.unit).bind(2, start.station).bind(3, start.procedure);
  q->bind(4, start.operator_name).bind(5, start.software_version).bind(6, start.git_hash);
  q->bind(7, self.host).bind(8, self.pid).bind(9, self.start_token);
  q->bind(10, or_now(start.start_utc)).bind(11, uuid_v7());
  q->bind(12, start.batch_uuid).bind(13, start.socket);
  q->run();
  return impl_->db.last_insert_rowid();
}

StepId ResultsStore::begin_step(RunId run, int index, std::string_view name,
                                std::string_view start_utc) {
  Lease q(impl_->cached(
      "INSERT INTO steps (run_id, idx, name, start_utc, status) VALUES (?, ?, ?, ?, 'running')"));
  q->bind(1, run).bind(2, index).bind(3, name).bind(4, or_now(start_utc));
  q->run();
  return impl_->db.last_insert_rowid();
}

void ResultsStore::finish_step(StepId step, StepStatus status, std::string_view message,
                               std::string_view end_utc) {
  if (status == StepStatus::kRunning) {
    throw DbError("database " + path().string() + ": finish_step(" + std::to_string(step) +
                  ") with status running");
  }
  Lease q(impl_->cached("UPDATE steps SET end_utc = ?, status = ?, message = ? WHERE id = ?"));
  q->bind(1, or_now(end_utc)).bind(2, to_string(status)).bind(3, message).bind(4, step);
  q->run();
  if (impl_->db.changes() == 0) {
    throw DbError("database " + path().string() + ": no step " + std::to_string(step));
  }
}

MeasurementId ResultsStore::add_measurement(RunId run, StepId step, const Measurement& m) {
  // INSERT ... SELECT FROM steps: inserts nothing unless the step belongs to the run.
  Lease q(impl_->cached(
      "INSERT INTO measurements (run_id, step_id, name, value, unit, low_limit, high_limit, "
      "expected, std_error, verdict, recorded_utc, marginal_low, marginal_high) "
      "SELECT run_id, id, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ? FROM steps WHERE id = ? AND run_id = ?"));
  q->bind(1, m.name).bind(2, m.value).bind(3, m.unit).bind(4, m.low).bind(5, m.high);
  if (m.expected) {
    q->bind(6, *m.expected ? 1 : 0);
  } else {
    q->bind_null(6);
  }
  q->bind(7, m.std_error).bind(8, to_string(m.verdict)).bind(9, utc_now());
  q->bind(10, m.marginal_low).bind(11, m.marginal_high);
  q->bind(12, step).bind(13, run);
  q->run();
  if (impl_->db.changes() == 0) {
    throw DbError("database " + path().string() + ": measurement '" + m.name + "': step " +
                  std::to_string(step) + " is not a step of run " + std::to_string(run));
  }
  return impl_->db.last_insert_rowid();
}

ArtifactId ResultsStore::add_artifact(RunId run, const Artifact& artifact) {
  Lease q(impl_->cached(
      "INSERT INTO artifacts (run_id, kind, path, size_bytes, sha256, complete, recorded_utc) "
      "VALUES (?, ?, ?, ?, ?, ?, ?)"));
  q->bind(1, run).bind(2, artifact.kind).bind(3, artifact.path).bind(4, artifact.size_bytes);
  q->bind(5, artifact.sha256).bind(6, artifact.complete ? 1 : 0).bind(7, utc_now());
  q->run();
  return impl_->db.last_insert_rowid();
}

ArtifactId ResultsStore::begin_artifact(RunId run, std::string_view kind, std::string_view path) {
  return add_artifact(run, {.kind = std::string(kind),
                            .path = std::string(path),
                            .size_bytes = 0,
                            .sha256 = {},
                            .complete = false});
}

void ResultsStore::finish_artifact(ArtifactId artifact, std::int64_t size_bytes,
                                   std::string_view sha256) {
  Lease q(impl_->cached(
      "UPDATE artifacts SET size_bytes = ?, sha256 = ?, complete = 1, recorded_utc = ? "
      "WHERE id = ?"));
  q->bind(1, size_bytes).bind(2, sha256).bind(3, utc_now()).bind(4, artifact);
  q->run();
  if (impl_->db.changes() == 0) {
    throw DbError("database " + path().string() + ": no artifact " + std::to_string(artifact));
  }
}

void ResultsStore::add_run_event(RunId run, const RunEvent& event) {
  Lease q(
      impl_->cached("INSERT INTO run_events (run_id, kind, actor, client, detail, recorded_utc) "
                    "VALUES (?, ?, ?, ?, ?, ?)"));
  q->bind(1, run).bind(2, event.kind).bind(3, event.actor).bind(4, event.client);
  q->bind(5, event.detail).bind(6, utc_now());
  q->run();
}

void ResultsStore::finish_run(RunId run, RunStatus status, std::string_view reason,
                              std::string_view end_utc) {
  if (status == RunStatus::kRunning) {
    throw DbError("database " + path().string() + ": finish_run(" + std::to_string(run) +
                  ") with status running");
  }
  Lease q(impl_->cached("UPDATE runs SET end_utc = ?, status = ?, reason = ? WHERE id = ?"));
  q->bind(1, or_now(end_utc)).bind(2, to_string(status)).bind(3, reason).bind(4, run);
  q->run();
  if (impl_->db.changes() == 0) {
    throw RunNotFound("database " + path().string() + ": no run " + std::to_string(run));
  }
}

}  // namespace hilt::db
