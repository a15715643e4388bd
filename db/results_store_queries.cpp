// ResultsStore's queries: the history listing, one run in full, the export table. Reads only.
#include <algorithm>
#include <map>
#include <unordered_map>
#include <utility>

#include "db/results_store.hpp"
#include "db/results_store_impl.hpp"
#include "db/utc_time.hpp"

namespace hilt::db {

using sqlite::Statement;

namespace {

// Columns of the run summary as run() reads them.
constexpr std::string_view kSummaryColumns = R"sql(
  r.id, r.start_utc, r.end_utc, u.serial_number, u.model, s.name, p.name, p.version, r.operator,
  r.status, r.reason, r.pass_count, r.fail_count, r.none_count, r.marginal_count,
  COALESCE(r.batch_uuid, ''), r.socket)sql";
constexpr std::string_view kSummaryFrom = R"sql(
FROM runs r
JOIN units u ON u.id = r.unit_id
JOIN stations s ON s.id = r.station_id
JOIN procedures p ON p.id = r.procedure_id
)sql";

constexpr std::string_view kMeasurementColumns =
    "m.name, m.value, m.unit, m.low_limit, m.high_limit, m.expected, m.std_error, m.verdict, "
    "m.marginal_low, m.marginal_high";

void read_summary(const Statement& row, RunSummary& summary) {
  summary.id = row.get_int64(0);
  row.get_text(1, summary.start_utc);
  row.get_text(2, summary.end_utc);
  row.get_text(3, summary.unit_serial);
  row.get_text(4, summary.unit_model);
  row.get_text(5, summary.station_name);
  row.get_text(6, summary.procedure_name);
  row.get_text(7, summary.procedure_version);
  row.get_text(8, summary.operator_name);
  summary.status = parse_run_status(row.get_text(9));
  row.get_text(10, summary.reason);
  summary.pass_count = row.get_int(11);
  summary.fail_count = row.get_int(12);
  summary.none_count = row.get_int(13);
  summary.marginal_count = row.get_int(14);
  row.get_text(15, summary.batch_uuid);
  row.get_text(16, summary.socket);
}

// Reads the kMeasurementColumns starting at `first`.
Measurement read_measurement(const Statement& row, int first) {
  Measurement m;
  m.name = row.get_text(first);
  m.value = row.get_double(first + 1);
  m.unit = row.get_text(first + 2);
  m.low = row.get_optional_double(first + 3);
  m.high = row.get_optional_double(first + 4);
  if (!row.is_null(first + 5)) m.expected = row.get_int64(first + 5) != 0;
  m.std_error = row.get_optional_double(first + 6);
  m.verdict = parse_verdict(row.get_text(first + 7));
  m.marginal_low = row.get_optional_double(first + 8);
  m.marginal_high = row.get_optional_double(first + 9);
  return m;
}

// The verdict counts of a run are settled in its row when it ends (schema version 3); while it
// is running they are counted from its measurements.
void count_verdicts(StatementCache& cached, RunSummary& summary) {
  if (summary.status != RunStatus::kRunning) return;
  Lease q(
      cached("SELECT COALESCE(SUM(verdict = 'pass'), 0), COALESCE(SUM(verdict = 'fail'), 0), "
             "COALESCE(SUM(verdict = 'none'), 0), COALESCE(SUM(verdict = 'marginal'), 0) "
             "FROM measurements WHERE run_id = ?"));
  q->bind(1, summary.id);
  q->step();
  summary.pass_count = q->get_int(0);
  summary.fail_count = q->get_int(1);
  summary.none_count = q->get_int(2);
  summary.marginal_count = q->get_int(3);
}

// ---- history ----

// Only the filters that are set go into the SQL, so SQLite can use the matching index; every value
// is a bound parameter (bind_history_filter).
std::string history_sql(const HistoryFilter& filter) {
  std::string sql =
      "SELECT r.id, r.start_utc, r.end_utc, r.unit_id, r.station_id, r.procedure_id, r.operator, "
      "r.status, r.reason, r.pass_count, r.fail_count, r.none_count, r.marginal_count, "
      "COALESCE(r.batch_uuid, ''), r.socket FROM runs r WHERE 1";
  if (filter.unit_serial)
    sql += " AND r.unit_id = (SELECT id FROM units WHERE serial_number = :unit)";
  if (filter.status) sql += " AND r.status = :status";
  if (filter.since_utc) sql += " AND r.start_utc >= :since";
  if (filter.before_utc) sql += " AND r.start_utc < :before";
  if (filter.station_name)
    sql += " AND r.station_id IN (SELECT id FROM stations WHERE name = :station)";
  if (filter.marginal_only) sql += " AND r.status = 'passed' AND r.marginal_count > 0";
  // The whole UUID or its start (history lines show its first 13 characters).
  if (filter.batch_uuid)
    sql += " AND r.batch_uuid IS NOT NULL AND substr(r.batch_uuid, 1, length(:batch)) = :batch";
  sql += " ORDER BY r.start_utc DESC, r.id DESC LIMIT :limit";
  return sql;
}

void bind_history_filter(Statement& q, const HistoryFilter& filter) {
  auto bind_named = [&](const char* name, auto value) { q.bind(q.parameter_index(name), value); };
  if (filter.unit_serial) bind_named(":unit", *filter.unit_serial);
  if (filter.status) bind_named(":status", to_string(*filter.status));
  if (filter.since_utc) bind_named(":since", normalize_utc(*filter.since_utc));
  if (filter.before_utc) bind_named(":before", normalize_utc(*filter.before_utc));
  if (filter.station_name) bind_named(":station", *filter.station_name);
  if (filter.batch_uuid) bind_named(":batch", *filter.batch_uuid);
  bind_named(":limit",
             filter.limit == 0 ? std::int64_t{-1} : static_cast<std::int64_t>(filter.limit));
}

// Two name columns of a unit, station or procedure by id, looked up on first sight: there are far
// fewer of them than runs, and joining them for every run was a third of the query time over
// 100 000 runs.
class NameCache {
 public:
  using Names = std::pair<std::string, std::string>;
  NameCache(StatementCache& cached, const char* query) : cached_(cached), query_(query) {}

  const Names& operator()(std::int64_t id) {
    auto it = names_.find(id);
    if (it != names_.end()) return it->second;
    Lease q(cached_(query_));
    q->bind(1, id);
    Names found;
    if (q->step()) found = {q->get_text(0), q->get_text(1)};
    return names_.emplace(id, std::move(found)).first->second;
  }

 private:
  StatementCache& cached_;
  const char* query_;
  std::unordered_map<std::int64_t, Names> names_;
};

// One history row into `summary` (reused: its strings keep their capacity).
class HistoryReader {
 public:
  explicit HistoryReader(StatementCache& cached)
      : units_(cached, "SELECT serial_number, model FROM units WHERE id = ?"),
        stations_(cached, "SELECT name, '' FROM stations WHERE id = ?"),
        procedures_(cached, "SELECT name, version FROM procedures WHERE id = ?") {}

  void read(const Statement& q, RunSummary& summary) {
    summary.id = q.get_int64(0);
    q.get_text(1, summary.start_utc);
    q.get_text(2, summary.end_utc);
    const NameCache::Names& unit = units_(q.get_int64(3));
    summary.unit_serial = unit.first;
    summary.unit_model = unit.second;
    summary.station_name = stations_(q.get_int64(4)).first;
    const NameCache::Names& procedure = procedures_(q.get_int64(5));
    summary.procedure_name = procedure.first;
    summary.procedure_version = procedure.second;
    q.get_text(6, summary.operator_name);
    summary.status = parse_run_status(q.get_text(7));
    q.get_text(8, summary.reason);
    summary.pass_count = q.get_int(9);
    summary.fail_count = q.get_int(10);
    summary.none_count = q.get_int(11);
    summary.marginal_count = q.get_int(12);
    q.get_text(13, summary.batch_uuid);
    q.get_text(14, summary.socket);
  }

 private:
  NameCache units_, stations_, procedures_;
};

// ---- one run ----

// The summary and traceability columns; throws RunNotFound.
void read_run_header(StatementCache& cached, RunId run, RunRecord& record) {
  const std::string sql = "SELECT " + std::string(kSummaryColumns) +
                          ", r.software_version, r.git_hash, r.host, r.pid, s.description, "
                          "s.config_sha256, p.sha256, r.uuid, r.fleet_synced_utc " +
                          std::string(kSummaryFrom) + " WHERE r.id = ?";
  Lease q(cached(sql));
  q->bind(1, run);
  if (!q->step()) {
    throw RunNotFound("database " + cached.db().path().string() + ": no run " +
                      std::to_string(run));
  }
  read_summary(*q, record.summary);
  record.software_version = q->get_text(17);
  record.git_hash = q->get_text(18);
  record.host = q->get_text(19);
  record.pid = q->get_int64(20);
  record.station_description = q->get_text(21);
  record.station_config_sha256 = q->get_text(22);
  record.procedure_sha256 = q->get_text(23);
  record.uuid = q->get_text(24);
  record.fleet_synced_utc = q->get_text(25);
}

// The run's steps in order; returns each step's position in `steps` by id.
std::map<StepId, std::size_t> read_steps(StatementCache& cached, RunId run,
                                         std::vector<StepRecord>& steps) {
  std::map<StepId, std::size_t> position;
  Lease q(cached(
      "SELECT id, idx, name, start_utc, end_utc, status, message FROM steps WHERE run_id = ? "
      "ORDER BY idx, id"));
  q->bind(1, run);
  while (q->step()) {
    StepRecord step;
    step.id = q->get_int64(0);
    step.index = q->get_int(1);
    step.name = q->get_text(2);
    step.start_utc = q->get_text(3);
    step.end_utc = q->get_text(4);
    step.status = parse_step_status(q->get_text(5));
    step.message = q->get_text(6);
    position[step.id] = steps.size();
    steps.push_back(std::move(step));
  }
  return position;
}

// Each measurement into its step, in the order they were recorded.
void read_measurements(StatementCache& cached, RunId run,
                       const std::map<StepId, std::size_t>& step_position,
                       std::vector<StepRecord>& steps) {
  Lease q(cached("SELECT m.id, m.step_id, m.recorded_utc, " + std::string(kMeasurementColumns) +
                 " FROM measurements m WHERE m.run_id = ? ORDER BY m.id"));
  q->bind(1, run);
  while (q->step()) {
    MeasurementRecord m;
    m.id = q->get_int64(0);
    m.step = q->get_int64(1);
    m.recorded_utc = q->get_text(2);
    m.measurement = read_measurement(*q, 3);
    steps[step_position.at(m.step)].measurements.push_back(std::move(m));
  }
}

std::vector<ArtifactRecord> read_artifacts(StatementCache& cached, RunId run) {
  std::vector<ArtifactRecord> artifacts;
  Lease q(
      cached("SELECT id, kind, path, size_bytes, sha256, recorded_utc, complete FROM artifacts "
             "WHERE run_id = ? ORDER BY id"));
  q->bind(1, run);
  while (q->step()) {
    ArtifactRecord a;
    a.id = q->get_int64(0);
    a.artifact.kind = q->get_text(1);
    a.artifact.path = q->get_text(2);
    a.artifact.size_bytes = q->get_int64(3);
    a.artifact.sha256 = q->get_text(4);
    a.recorded_utc = q->get_text(5);
    a.artifact.complete = q->get_int(6) != 0;
    artifacts.push_back(std::move(a));
  }
  return artifacts;
}

// Who did what to the run, in order (schema version 4).
std::vector<RunEventRecord> read_events(StatementCache& cached, RunId run) {
  std::vector<RunEventRecord> events;
  Lease q(cached(
      "SELECT id, kind, actor, client, detail, recorded_utc FROM run_events WHERE run_id = ? "
      "ORDER BY id"));
  q->bind(1, run);
  while (q->step()) {
    RunEventRecord e;
    e.id = q->get_int64(0);
    e.event = {q->get_text(1), q->get_text(2), q->get_text(3), q->get_text(4)};
    e.recorded_utc = q->get_text(5);
    events.push_back(std::move(e));
  }
  return events;
}

// ---- export ----

std::string export_sql(const ExportFilter& filter) {
  std::string sql =
      "SELECT r.id, u.serial_number, s.name, p.name, p.version, r.start_utc, r.status, st.idx, "
      "st.name, " +
      std::string(kMeasurementColumns) +
      " FROM measurements m JOIN steps st ON st.id = m.step_id JOIN runs r ON r.id = m.run_id "
      "JOIN units u ON u.id = r.unit_id JOIN stations s ON s.id = r.station_id "
      "JOIN procedures p ON p.id = r.procedure_id";
  sql += " WHERE 1";
  if (filter.since_utc) sql += " AND r.start_utc >= :since";
  if (filter.before_utc) sql += " AND r.start_utc < :before";
  if (filter.unit_serial) sql += " AND u.serial_number = :unit";
  if (filter.status) sql += " AND r.status = :status";
  if (filter.station_name) sql += " AND s.name = :station";
  sql += " ORDER BY r.start_utc, r.id, st.idx, m.id";
  return sql;
}

void bind_export_filter(Statement& q, const ExportFilter& filter) {
  auto bind_named = [&](const char* name, auto value) { q.bind(q.parameter_index(name), value); };
  if (filter.since_utc) bind_named(":since", normalize_utc(*filter.since_utc));
  if (filter.before_utc) bind_named(":before", normalize_utc(*filter.before_utc));
  if (filter.unit_serial) bind_named(":unit", *filter.unit_serial);
  if (filter.status) bind_named(":status", to_string(*filter.status));
  if (filter.station_name) bind_named(":station", *filter.station_name);
}

void read_export_row(const Statement& q, ExportRow& row) {
  row.run = q.get_int64(0);
  row.unit_serial = q.get_text(1);
  row.station_name = q.get_text(2);
  row.procedure_name = q.get_text(3);
  row.procedure_version = q.get_text(4);
  row.run_start_utc = q.get_text(5);
  row.run_status = parse_run_status(q.get_text(6));
  row.step_index = q.get_int(7);
  row.step_name = q.get_text(8);
  row.measurement = read_measurement(q, 9);
}

}  // namespace

std::vector<RunSummary> ResultsStore::history(const HistoryFilter& filter) const {
  std::vector<RunSummary> runs;
  for_each_run(filter, [&](const RunSummary& run) { runs.push_back(run); });
  return runs;
}

void ResultsStore::for_each_run(const HistoryFilter& filter,
                                const std::function<void(const RunSummary&)>& sink) const {
  // Runs only, in the order of the runs_history index (which covers every column read here); the
  // names of units, stations and procedures come from HistoryReader's caches.
  Lease q(impl_->cached(history_sql(filter)));
  bind_history_filter(*q, filter);
  HistoryReader reader(impl_->cached);
  RunSummary summary;
  while (q->step()) {
    reader.read(*q, summary);
    count_verdicts(impl_->cached, summary);
    sink(summary);
  }
}

RunRecord ResultsStore::run(RunId run) const {
  RunRecord record;
  read_run_header(impl_->cached, run, record);
  count_verdicts(impl_->cached, record.summary);
  const std::map<StepId, std::size_t> step_position = read_steps(impl_->cached, run, record.steps);
  read_measurements(impl_->cached, run, step_position, record.steps);
  record.artifacts = read_artifacts(impl_->cached, run);
  record.events = read_events(impl_->cached, run);
  if (!record.summary.batch_uuid.empty()) {
    HistoryFilter batch;
    batch.batch_uuid = record.summary.batch_uuid;
    record.batch = history(batch);
    std::ranges::sort(record.batch, {}, &RunSummary::socket);
  }
  return record;
}

void ResultsStore::export_rows(const ExportFilter& filter,
                               const std::function<void(const ExportRow&)>& sink) const {
  Lease q(impl_->cached(export_sql(filter)));
  bind_export_filter(*q, filter);
  ExportRow row;
  while (q->step()) {
    read_export_row(*q, row);
    sink(row);
  }
}

}  // namespace hilt::db
