#include "db/fleet/sync.hpp"

#include <unistd.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <tuple>

#include "core/version.hpp"
#include "db/fleet/central_schema.hpp"
#include "db/json_records.hpp"

namespace hilt::fleet {
namespace {

using db::text_or_null;
using nlohmann::json;

// ---- The batch: the runs of one transaction as JSON arrays, one per central table ----

// PostgreSQL text cannot hold NUL; invalid UTF-8 becomes U+FFFD when the batch is serialised.
// The station's database keeps the original bytes.
std::string text_of(std::string_view text) {
  std::string out(text);
  for (std::size_t at = out.find('\0'); at != std::string::npos; at = out.find('\0', at))
    out.replace(at, 1, "\xEF\xBF\xBD");
  return out;
}

// Every string of a record's JSON form through text_of.
json without_nul(json j) {
  if (j.is_string()) return text_of(j.get_ref<const std::string&>());
  if (j.is_structured())
    for (json& item : j) item = without_nul(std::move(item));
  return j;
}

using ProcedureKey = std::tuple<std::string, std::string, std::string>;

struct Batch {
  std::vector<db::RunId> ids;
  std::vector<std::string> uuids;
  std::set<ProcedureKey> procedure_keys;  // the procedures this batch sends
  json procedures = json::array();
  json runs = json::array();
  json steps = json::array();
  json measurements = json::array();
  json artifacts = json::array();
};

// Adds a run to the batch, with its procedure unless the server has it from an earlier batch.
void add_run(Batch& batch, db::ResultsStore& store, db::RunId id,
             const std::set<ProcedureKey>& procedures_committed) {
  const db::RunRecord run = store.run(id);
  const db::RunSummary& s = run.summary;
  ProcedureKey key{s.procedure_name, s.procedure_version, run.procedure_sha256};
  if (!procedures_committed.contains(key) && batch.procedure_keys.insert(key).second) {
    const db::Procedure p = store.procedure_of(id);
    batch.procedures.push_back({{"name", text_of(p.name)},
                                {"version", text_of(p.version)},
                                {"sha256", text_of(p.sha256)},
                                {"text", text_of(p.text)}});
  }
  batch.runs.push_back({{"uuid", run.uuid},
                        {"station_run_id", s.id},
                        {"station_name", text_of(s.station_name)},
                        {"station_description", text_of(run.station_description)},
                        {"station_config_sha256", text_of(run.station_config_sha256)},
                        {"unit_serial", text_of(s.unit_serial)},
                        {"unit_model", text_of(s.unit_model)},
                        {"procedure_name", text_of(s.procedure_name)},
                        {"procedure_version", text_of(s.procedure_version)},
                        {"procedure_sha256", text_of(run.procedure_sha256)},
                        {"operator", text_of(s.operator_name)},
                        {"software_version", text_of(run.software_version)},
                        {"git_hash", text_of(run.git_hash)},
                        {"host", text_of(run.host)},
                        {"pid", run.pid},
                        {"start_utc", s.start_utc},
                        {"end_utc", text_or_null(s.end_utc)},
                        {"status", hilt::to_string(s.status)},
                        {"reason", text_of(s.reason)},
                        {"pass_count", s.pass_count},
                        {"fail_count", s.fail_count},
                        {"none_count", s.none_count},
                        {"marginal_count", s.marginal_count},
                        {"batch_uuid", text_or_null(s.batch_uuid)},
                        {"socket", text_of(s.socket)}});
  // Steps, measurements and artifacts in their one JSON form (db/json_records.hpp), keyed by
  // the run's UUID and their ids in the station's database.
  for (const db::StepRecord& step : run.steps) {
    json s = db::to_json(step);
    s["run_uuid"] = run.uuid;
    batch.steps.push_back(without_nul(std::move(s)));
    for (const db::MeasurementRecord& record : step.measurements) {
      json m = db::to_json(record);
      m["run_uuid"] = run.uuid;
      m["local_id"] = record.id;
      m["step_idx"] = step.index;
      m["step_name"] = step.name;
      batch.measurements.push_back(without_nul(std::move(m)));
    }
  }
  for (const db::ArtifactRecord& a : run.artifacts) {
    json j = db::to_json(a);
    j["run_uuid"] = run.uuid;
    j["local_id"] = a.id;
    batch.artifacts.push_back(without_nul(std::move(j)));
  }
  batch.ids.push_back(id);
  batch.uuids.push_back(run.uuid);
}

std::string dump(const json& j) { return db::dump_json(j, -1); }

// ---- The statements: json_to_recordset turns each array into rows; ordered inserts take their
// row locks in one order, so two stations sending the same procedure wait, never deadlock ----

constexpr const char* kInsertProcedures = R"sql(
INSERT INTO hilt.procedures (name, version, sha256, text)
SELECT name, version, sha256, text
FROM json_to_recordset($1::json) AS p(name text, version text, sha256 text, text text)
ORDER BY name, version, sha256
ON CONFLICT (name, version, sha256) DO NOTHING)sql";

constexpr const char* kInsertRuns = R"sql(
INSERT INTO hilt.runs (uuid, station_uuid, station_run_id, station_name, station_description,
  station_config_sha256, unit_serial, unit_model, procedure_id, operator, software_version,
  git_hash, host, pid, start_utc, end_utc, clock_offset_s, start_at, status, reason, pass_count,
  fail_count, none_count, marginal_count, batch_uuid, socket)
SELECT r.uuid, $2::uuid, r.station_run_id, r.station_name, r.station_description,
  r.station_config_sha256, r.unit_serial, r.unit_model, p.id, r.operator, r.software_version,
  r.git_hash, r.host, r.pid, r.start_utc, r.end_utc, $3::float8,
  r.start_utc + $3::float8 * interval '1 second', r.status, r.reason, r.pass_count,
  r.fail_count, r.none_count, r.marginal_count, r.batch_uuid, COALESCE(r.socket, '')
FROM json_to_recordset($1::json) AS r(uuid uuid, station_run_id bigint, station_name text,
  station_description text, station_config_sha256 text, unit_serial text, unit_model text,
  procedure_name text, procedure_version text, procedure_sha256 text, operator text,
  software_version text, git_hash text, host text, pid bigint, start_utc timestamptz,
  end_utc timestamptz, status text, reason text, pass_count integer, fail_count integer,
  none_count integer, marginal_count integer, batch_uuid uuid, socket text)
JOIN hilt.procedures p ON p.name = r.procedure_name AND p.version = r.procedure_version
  AND p.sha256 = r.procedure_sha256
ORDER BY r.uuid
ON CONFLICT (uuid) DO NOTHING
RETURNING uuid)sql";

constexpr const char* kInsertSteps = R"sql(
INSERT INTO hilt.steps (run_uuid, idx, name, start_utc, end_utc, status, message)
SELECT run_uuid, "index", name, start_utc, end_utc, status, message
FROM json_to_recordset($1::json) AS s(run_uuid uuid, "index" integer, name text,
  start_utc timestamptz, end_utc timestamptz, status text, message text)
ORDER BY run_uuid, "index"
ON CONFLICT (run_uuid, idx) DO NOTHING)sql";

// The run's columns the trend index keeps come from the batch's runs ($2, the same JSON as for
// the runs) with the same start_at as theirs ($3: the clock offset).
constexpr const char* kInsertMeasurements = R"sql(
INSERT INTO hilt.measurements (run_uuid, local_id, step_idx, step_name, start_at, station_name,
  unit_serial, unit_model, station_run_id, name, value, unit, low_limit, high_limit, expected,
  std_error, verdict, recorded_utc, marginal_low, marginal_high)
SELECT m.run_uuid, m.local_id, m.step_idx, m.step_name,
  r.start_utc + $3::float8 * interval '1 second', r.station_name, r.unit_serial, r.unit_model,
  r.station_run_id, m.name, m.value, m.unit, m.low, m.high, m.expected, m.std_error,
  m.verdict, m.recorded_utc, m.marginal_low, m.marginal_high
FROM json_to_recordset($1::json) AS m(run_uuid uuid, local_id bigint, step_idx integer,
  step_name text, name text, value float8, unit text, low float8, high float8,
  expected boolean, std_error float8, verdict text, recorded_utc timestamptz,
  marginal_low float8, marginal_high float8)
JOIN json_to_recordset($2::json) AS r(uuid uuid, start_utc timestamptz, station_name text,
  unit_serial text, unit_model text, station_run_id bigint) ON r.uuid = m.run_uuid
ORDER BY m.run_uuid, m.local_id
ON CONFLICT (run_uuid, local_id) DO NOTHING)sql";

constexpr const char* kInsertArtifacts = R"sql(
INSERT INTO hilt.artifacts (run_uuid, local_id, kind, path, size_bytes, sha256, complete,
  recorded_utc)
SELECT run_uuid, local_id, kind, path, size_bytes, sha256, complete, recorded_utc
FROM json_to_recordset($1::json) AS a(run_uuid uuid, local_id bigint, kind text, path text,
  size_bytes bigint, sha256 text, complete boolean, recorded_utc timestamptz)
ORDER BY run_uuid, local_id
ON CONFLICT (run_uuid, local_id) DO NOTHING)sql";

constexpr const char* kUpsertStation = R"sql(
INSERT INTO hilt.stations (uuid, name, host, hilt_version, clock_offset_s)
VALUES ($1::uuid, $2, $3, $4, $5::float8)
ON CONFLICT (uuid) DO UPDATE SET name = excluded.name, host = excluded.host,
  hilt_version = excluded.hilt_version, clock_offset_s = excluded.clock_offset_s,
  last_sync_at = now())sql";

// Uploads one batch in one transaction; returns how many of its runs were new on the server.
std::size_t upload(pg::Connection& connection, const Batch& batch, const std::string& station,
                   const std::string& offset) {
  const std::string what = batch.ids.size() == 1
                               ? "uploading run " + std::to_string(batch.ids[0])
                               : "uploading runs " + std::to_string(batch.ids.front()) + ".." +
                                     std::to_string(batch.ids.back());
  const std::string runs = dump(batch.runs);
  pg::Transaction transaction(connection);
  connection.exec(kInsertProcedures, {dump(batch.procedures)}, what);
  const pg::Result inserted = connection.exec(kInsertRuns, {runs, station, offset}, what);
  connection.exec(kInsertSteps, {dump(batch.steps)}, what);
  connection.exec(kInsertMeasurements, {dump(batch.measurements), runs, offset}, what);
  connection.exec(kInsertArtifacts, {dump(batch.artifacts)}, what);
  // Every run of the batch is on the server now (new or from before) before it is acknowledged:
  // a run whose procedure row were missing would have been left out by the join above.
  std::string uuids = "{";
  for (const std::string& uuid : batch.uuids) uuids += (uuids.size() > 1 ? "," : "") + uuid;
  uuids += "}";
  const pg::Result present =
      connection.exec("SELECT count(*) FROM hilt.runs WHERE uuid = ANY($1::uuid[])", {uuids}, what);
  if (present.get_int64(0, 0) != static_cast<std::int64_t>(batch.uuids.size())) {
    throw FleetError("fleet server " + connection.display() + ": " + what + ": only " +
                         std::to_string(present.get_int64(0, 0)) + " of " +
                         std::to_string(batch.uuids.size()) + " runs arrived; nothing committed",
                     "", false);
  }
  transaction.commit();
  return static_cast<std::size_t>(inserted.rows());
}

std::string host_name() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0) return "";
  return name;
}

// The station's station name for the server's stations table: that of its newest run.
std::string station_name_of(const db::ResultsStore& store) {
  db::HistoryFilter newest;
  newest.limit = 1;
  const std::vector<db::RunSummary> runs = store.history(newest);
  return runs.empty() ? std::string() : runs[0].station_name;
}

double unix_seconds(std::chrono::system_clock::time_point t) {
  return std::chrono::duration<double>(t.time_since_epoch()).count();
}

std::string offset_text(double seconds) {
  char text[64];
  std::snprintf(text, sizeof text, "%.6f", seconds);
  return text;
}

// Server minus station clock, from one query: the server's time against the middle of the
// station's times before and after it (uncertain by half the round trip).
double measure_clock_offset(pg::Connection& connection, const SyncOptions& options) {
  const double before = unix_seconds(options.station_clock());
  const double server = connection.server_time_s();
  const double after = unix_seconds(options.station_clock());
  return server - 0.5 * (before + after);
}

// The station's row is a heartbeat (name, host, version, clock): it need not wait for the
// server's disk, so a sync with nothing to send costs no fsync. The runs' commits do wait.
void register_station(pg::Connection& connection, db::ResultsStore& store,
                      const std::string& station, double clock_offset_s) {
  pg::Transaction heartbeat(connection);
  connection.exec("SET LOCAL synchronous_commit = off");
  connection.exec(kUpsertStation,
                  {station, station_name_of(store), host_name(),
                   std::string(kVersion) + " (" + kGitHash + ")", offset_text(clock_offset_s)},
                  "registering the station");
  heartbeat.commit();
}

// Sends the outbox batch by batch, each acknowledged in the station's database once committed.
class Uploader {
 public:
  Uploader(pg::Connection& connection, db::ResultsStore& store, std::string station,
           std::string offset, SyncReport& report)
      : connection_(connection),
        store_(store),
        station_(std::move(station)),
        offset_(std::move(offset)),
        report_(report) {}

  // One run the server refuses must not hold back the others: a refused batch is sent again one
  // run at a time, and a refused run is left pending with its reason. A lost connection throws.
  void send_batch(const std::vector<db::RunId>& ids) {
    try {
      send(batch_of(ids));
    } catch (const FleetError& e) {
      if (e.connection_problem()) throw;
      if (ids.size() == 1) {
        report_.refused.push_back(e.what());
        return;
      }
      for (const db::RunId id : ids) {
        try {
          send(batch_of({id}));
        } catch (const FleetError& single) {
          if (single.connection_problem()) throw;
          report_.refused.push_back(single.what());
        }
      }
    }
  }

 private:
  Batch batch_of(const std::vector<db::RunId>& ids) {
    Batch batch;
    for (const db::RunId id : ids) add_run(batch, store_, id, procedures_committed_);
    return batch;
  }

  void send(const Batch& batch) {
    report_.already_there += batch.ids.size() - upload(connection_, batch, station_, offset_);
    store_.acknowledge_synced(batch.ids);
    report_.uploaded += batch.ids.size();
    procedures_committed_.insert(batch.procedure_keys.begin(), batch.procedure_keys.end());
  }

  pg::Connection& connection_;
  db::ResultsStore& store_;
  std::string station_, offset_;
  SyncReport& report_;
  std::set<ProcedureKey> procedures_committed_;  // the server has them: not sent again
};

// What the station's database records of an attempt that reached the end: "" when all went.
std::string refused_message(const SyncReport& report) {
  if (report.refused.empty()) return "";
  std::string message = std::to_string(report.refused.size()) +
                        " run(s) refused by the server, left pending: " + report.refused[0];
  if (report.refused.size() > 1) message += " (and more)";
  return message;
}

}  // namespace

SyncReport sync(db::ResultsStore& store, const FleetTarget& target, const SyncOptions& options) {
  SyncReport report;
  report.target = target.display();
  try {
    pg::Connection connection(target, options.connect);
    ensure_central_schema(connection, SchemaUse::write);
    report.clock_offset_s = measure_clock_offset(connection, options);
    report.clock_offset_applied_s =
        std::abs(report.clock_offset_s) <= kClockToleranceS ? 0.0 : report.clock_offset_s;
    const std::string station = store.station_uuid();
    register_station(connection, store, station, report.clock_offset_s);

    const std::size_t total = store.fleet_sync_status().pending;
    Uploader uploader(connection, store, station, offset_text(report.clock_offset_applied_s),
                      report);
    db::RunId after = 0;
    for (std::vector<db::RunId> ids;
         !(ids = store.outbox(options.runs_per_transaction, after)).empty();) {
      after = ids.back();
      uploader.send_batch(ids);
      if (options.progress) options.progress(report.uploaded, total);
    }
    report.pending = store.fleet_sync_status().pending;
    store.record_sync_attempt(report.target, refused_message(report),
                              static_cast<std::int64_t>(report.uploaded));
    return report;
  } catch (const FleetError& e) {
    const std::size_t pending = store.fleet_sync_status().pending;
    std::string message = e.what();
    message += "; " + std::to_string(report.uploaded) + " run(s) uploaded before, " +
               std::to_string(pending) + " pending (a later `hilt sync` sends them)";
    store.record_sync_attempt(report.target, message, static_cast<std::int64_t>(report.uploaded));
    throw FleetError(message, e.sqlstate(), e.connection_problem());
  }
}

}  // namespace hilt::fleet
