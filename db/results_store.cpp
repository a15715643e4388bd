#include "db/results_store.hpp"

#include <cctype>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <map>
#include <unordered_map>

#include "core/sha256.hpp"
#include "db/process_identity.hpp"
#include "db/schema.hpp"
#include "db/sqlite.hpp"

namespace hilt::db {

using sqlite::Database;
using sqlite::Statement;
using sqlite::Transaction;

namespace {

// Resets a cached statement when the caller is done with it, so that no read transaction stays
// open (which would hold back WAL checkpoints) and bindings do not leak into the next use.
class Lease {
 public:
  explicit Lease(Statement& statement) : statement_(statement) {}
  Lease(const Lease&) = delete;
  Lease& operator=(const Lease&) = delete;
  ~Lease() { statement_.reset(); }
  Statement* operator->() const noexcept { return &statement_; }
  Statement& operator*() const noexcept { return statement_; }

 private:
  Statement& statement_;
};

std::string or_now(std::string_view utc) { return utc.empty() ? utc_now() : std::string(utc); }

// Columns of the run summary, shared by history() and run().
constexpr std::string_view kSummaryColumns = R"sql(
  r.id, r.start_utc, r.end_utc, u.serial_number, u.model, s.name, p.name, p.version, r.operator,
  r.status, r.reason, r.pass_count, r.fail_count, r.none_count)sql";
constexpr std::string_view kSummaryFrom = R"sql(
FROM runs r
JOIN units u ON u.id = r.unit_id
JOIN stations s ON s.id = r.station_id
JOIN procedures p ON p.id = r.procedure_id
)sql";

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
}

// Reads measurement columns starting at `first`: name, value, unit, low, high, expected,
// std_error, verdict.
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
  return m;
}

constexpr std::string_view kMeasurementColumns =
    "m.name, m.value, m.unit, m.low_limit, m.high_limit, m.expected, m.std_error, m.verdict";

}  // namespace

struct ResultsStore::Impl {
  Impl(const std::filesystem::path& file, int flags) : db(file, flags) {}

  // The verdict counts of a run are settled in its row when it ends (schema version 3); while it
  // is running they are counted from its measurements.
  void count_verdicts(RunSummary& summary) {
    Lease q(
        cached("SELECT COALESCE(SUM(verdict = 'pass'), 0), COALESCE(SUM(verdict = 'fail'), 0), "
               "COALESCE(SUM(verdict = 'none'), 0) FROM measurements WHERE run_id = ?"));
    q->bind(1, summary.id);
    q->step();
    summary.pass_count = q->get_int(0);
    summary.fail_count = q->get_int(1);
    summary.none_count = q->get_int(2);
  }

  // Prepared once per connection: the write path runs thousands of times per run.
  Statement& cached(std::string_view sql) {
    auto it = statements.find(std::string(sql));
    if (it == statements.end()) {
      it = statements.emplace(std::string(sql), std::make_unique<Statement>(db, sql)).first;
    }
    return *it->second;
  }

  Database db;  // declared before the statements: destroyed after them
  std::map<std::string, std::unique_ptr<Statement>> statements;
  OpenReport report;
  ProcessIdentity self = current_process();
};

ResultsStore::ResultsStore(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ResultsStore::ResultsStore(ResultsStore&&) noexcept = default;
ResultsStore& ResultsStore::operator=(ResultsStore&&) noexcept = default;
ResultsStore::~ResultsStore() = default;

ResultsStore ResultsStore::open(const std::filesystem::path& path, const OpenOptions& options) {
  std::error_code ec;
  const bool exists = std::filesystem::exists(path, ec);
  if (!exists && !options.create_if_missing) {
    throw DbError("database " + path.string() +
                  ": no such file (a run creates it; choose another with --db or HILT_DB)");
  }
  if (exists && !std::filesystem::is_regular_file(path, ec)) {
    throw DbError("database " + path.string() + ": not a regular file");
  }
  int flags = SQLITE_OPEN_READWRITE;
  if (options.create_if_missing) flags |= SQLITE_OPEN_CREATE;
  auto impl = std::make_unique<Impl>(path, flags);
  Database& db = impl->db;
  db.set_busy_timeout(options.busy_timeout_ms);

  // Read before anything writes: a file that is not a database fails here, untouched.
  const int version = read_user_version(db);
  if (version > schema_version() ||
      (version > 0 && version < schema_version() && !options.migrate)) {
    migrate(db, options.migrate);  // throws "newer" or "older, run hilt db migrate"
  }
  db.exec("PRAGMA journal_mode = WAL");
  db.exec("PRAGMA foreign_keys = ON");
  db.exec("PRAGMA wal_autocheckpoint = 8192");
  db.exec("PRAGMA journal_size_limit = 67108864");
  db.exec(options.durability == Durability::full ? "PRAGMA synchronous = FULL"
                                                 : "PRAGMA synchronous = NORMAL");
  const MigrationResult migration = migrate(db, options.migrate);
  impl->report.version_found = migration.from;
  impl->report.version_now = migration.to;
  impl->report.backup = migration.backup;

  ResultsStore store(std::move(impl));
  if (options.recover_interrupted) {
    store.impl_->report.interrupted_runs = store.recover_interrupted_runs();
  }
  return store;
}

const std::filesystem::path& ResultsStore::path() const noexcept { return impl_->db.path(); }
const OpenReport& ResultsStore::open_report() const noexcept { return impl_->report; }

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
      "host, pid, writer_token, start_utc, status) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, 'running')"));
  const ProcessIdentity& self = impl_->self;
  q->bind(1, start.unit).bind(2, start.station).bind(3, start.procedure);
  q->bind(4, start.operator_name).bind(5, start.software_version).bind(6, start.git_hash);
  q->bind(7, self.host).bind(8, self.pid).bind(9, self.start_token);
  q->bind(10, or_now(start.start_utc));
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
  if (status == StepStatus::running) {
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
      "expected, std_error, verdict, recorded_utc) "
      "SELECT run_id, id, ?, ?, ?, ?, ?, ?, ?, ?, ? FROM steps WHERE id = ? AND run_id = ?"));
  q->bind(1, m.name).bind(2, m.value).bind(3, m.unit).bind(4, m.low).bind(5, m.high);
  if (m.expected) {
    q->bind(6, *m.expected ? 1 : 0);
  } else {
    q->bind_null(6);
  }
  q->bind(7, m.std_error).bind(8, to_string(m.verdict)).bind(9, utc_now());
  q->bind(10, step).bind(11, run);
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

void ResultsStore::finish_run(RunId run, RunStatus status, std::string_view reason,
                              std::string_view end_utc) {
  if (status == RunStatus::running) {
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

void ResultsStore::add_run_event(RunId run, const RunEvent& event) {
  Lease q(
      impl_->cached("INSERT INTO run_events (run_id, kind, actor, client, detail, recorded_utc) "
                    "VALUES (?, ?, ?, ?, ?, ?)"));
  q->bind(1, run).bind(2, event.kind).bind(3, event.actor).bind(4, event.client);
  q->bind(5, event.detail).bind(6, utc_now());
  q->run();
}

std::vector<RunSummary> ResultsStore::history(const HistoryFilter& filter) const {
  std::vector<RunSummary> runs;
  for_each_run(filter, [&](const RunSummary& run) { runs.push_back(run); });
  return runs;
}

void ResultsStore::for_each_run(const HistoryFilter& filter,
                                const std::function<void(const RunSummary&)>& sink) const {
  // Runs only, in the order of the runs_history index (which covers every column read here); unit,
  // station and procedure names come from small per-call caches filled on first sight (there are
  // far fewer of them than runs, and joining them for every run was a third of the query time over
  // 100 000 runs). Only the filters that are set go into the SQL, so SQLite can use the matching
  // index; every value is a bound parameter.
  std::string sql =
      "SELECT r.id, r.start_utc, r.end_utc, r.unit_id, r.station_id, r.procedure_id, r.operator, "
      "r.status, r.reason, r.pass_count, r.fail_count, r.none_count FROM runs r WHERE 1";
  if (filter.unit_serial)
    sql += " AND r.unit_id = (SELECT id FROM units WHERE serial_number = :unit)";
  if (filter.status) sql += " AND r.status = :status";
  if (filter.since_utc) sql += " AND r.start_utc >= :since";
  if (filter.before_utc) sql += " AND r.start_utc < :before";
  if (filter.station_name)
    sql += " AND r.station_id IN (SELECT id FROM stations WHERE name = :station)";
  sql += " ORDER BY r.start_utc DESC, r.id DESC LIMIT :limit";
  Lease q(impl_->cached(sql));
  auto bind_named = [&](const char* name, auto value) { q->bind(q->parameter_index(name), value); };
  if (filter.unit_serial) bind_named(":unit", *filter.unit_serial);
  if (filter.status) bind_named(":status", to_string(*filter.status));
  if (filter.since_utc) bind_named(":since", normalize_utc(*filter.since_utc));
  if (filter.before_utc) bind_named(":before", normalize_utc(*filter.before_utc));
  if (filter.station_name) bind_named(":station", *filter.station_name);
  bind_named(":limit",
             filter.limit == 0 ? std::int64_t{-1} : static_cast<std::int64_t>(filter.limit));

  using Names = std::pair<std::string, std::string>;
  std::unordered_map<std::int64_t, Names> units;
  std::unordered_map<std::int64_t, Names> stations;
  std::unordered_map<std::int64_t, Names> procedures;
  auto lookup = [this](std::unordered_map<std::int64_t, Names>& cache, std::int64_t id,
                       const char* query) -> const Names& {
    auto it = cache.find(id);
    if (it != cache.end()) return it->second;
    Lease names(impl_->cached(query));
    names->bind(1, id);
    Names found;
    if (names->step()) found = {names->get_text(0), names->get_text(1)};
    return cache.emplace(id, std::move(found)).first->second;
  };
  RunSummary summary;
  while (q->step()) {
    summary.id = q->get_int64(0);
    q->get_text(1, summary.start_utc);
    q->get_text(2, summary.end_utc);
    const Names& unit =
        lookup(units, q->get_int64(3), "SELECT serial_number, model FROM units WHERE id = ?");
    summary.unit_serial = unit.first;
    summary.unit_model = unit.second;
    summary.station_name =
        lookup(stations, q->get_int64(4), "SELECT name, '' FROM stations WHERE id = ?").first;
    const Names& procedure =
        lookup(procedures, q->get_int64(5), "SELECT name, version FROM procedures WHERE id = ?");
    summary.procedure_name = procedure.first;
    summary.procedure_version = procedure.second;
    q->get_text(6, summary.operator_name);
    summary.status = parse_run_status(q->get_text(7));
    q->get_text(8, summary.reason);
    summary.pass_count = q->get_int(9);
    summary.fail_count = q->get_int(10);
    summary.none_count = q->get_int(11);
    if (summary.status == RunStatus::running) impl_->count_verdicts(summary);
    sink(summary);
  }
}

RunRecord ResultsStore::run(RunId run) const {
  RunRecord record;
  const std::string sql = "SELECT " + std::string(kSummaryColumns) +
                          ", r.software_version, r.git_hash, r.host, r.pid, s.description, "
                          "s.config_sha256, p.sha256 " +
                          std::string(kSummaryFrom) + " WHERE r.id = ?";
  {
    Lease q(impl_->cached(sql));
    q->bind(1, run);
    if (!q->step()) {
      throw RunNotFound("database " + path().string() + ": no run " + std::to_string(run));
    }
    read_summary(*q, record.summary);
    if (record.summary.status == RunStatus::running) impl_->count_verdicts(record.summary);
    record.software_version = q->get_text(14);
    record.git_hash = q->get_text(15);
    record.host = q->get_text(16);
    record.pid = q->get_int64(17);
    record.station_description = q->get_text(18);
    record.station_config_sha256 = q->get_text(19);
    record.procedure_sha256 = q->get_text(20);
  }
  std::map<StepId, std::size_t> step_position;
  {
    Lease q(impl_->cached(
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
      step_position[step.id] = record.steps.size();
      record.steps.push_back(std::move(step));
    }
  }
  {
    Lease q(impl_->cached("SELECT m.id, m.step_id, m.recorded_utc, " +
                          std::string(kMeasurementColumns) +
                          " FROM measurements m WHERE m.run_id = ? ORDER BY m.id"));
    q->bind(1, run);
    while (q->step()) {
      MeasurementRecord m;
      m.id = q->get_int64(0);
      m.step = q->get_int64(1);
      m.recorded_utc = q->get_text(2);
      m.measurement = read_measurement(*q, 3);
      record.steps[step_position.at(m.step)].measurements.push_back(std::move(m));
    }
  }
  {
    Lease q(impl_->cached(
        "SELECT id, kind, path, size_bytes, sha256, recorded_utc, complete FROM artifacts "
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
      record.artifacts.push_back(std::move(a));
    }
  }
  {
    Lease q(impl_->cached(
        "SELECT id, kind, actor, client, detail, recorded_utc FROM run_events WHERE run_id = ? "
        "ORDER BY id"));
    q->bind(1, run);
    while (q->step()) {
      RunEventRecord e;
      e.id = q->get_int64(0);
      e.event = {q->get_text(1), q->get_text(2), q->get_text(3), q->get_text(4)};
      e.recorded_utc = q->get_text(5);
      record.events.push_back(std::move(e));
    }
  }
  return record;
}

void ResultsStore::export_rows(const ExportFilter& filter,
                               const std::function<void(const ExportRow&)>& sink) const {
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
  Lease q(impl_->cached(sql));
  auto bind_named = [&](const char* name, auto value) { q->bind(q->parameter_index(name), value); };
  if (filter.since_utc) bind_named(":since", normalize_utc(*filter.since_utc));
  if (filter.before_utc) bind_named(":before", normalize_utc(*filter.before_utc));
  if (filter.unit_serial) bind_named(":unit", *filter.unit_serial);
  if (filter.status) bind_named(":status", to_string(*filter.status));
  if (filter.station_name) bind_named(":station", *filter.station_name);
  ExportRow row;
  while (q->step()) {
    row.run = q->get_int64(0);
    row.unit_serial = q->get_text(1);
    row.station_name = q->get_text(2);
    row.procedure_name = q->get_text(3);
    row.procedure_version = q->get_text(4);
    row.run_start_utc = q->get_text(5);
    row.run_status = parse_run_status(q->get_text(6));
    row.step_index = q->get_int(7);
    row.step_name = q->get_text(8);
    row.measurement = read_measurement(*q, 9);
    sink(row);
  }
}

std::vector<RunId> ResultsStore::recover_interrupted_runs() {
  struct Candidate {
    RunId id;
    ProcessIdentity writer;
  };
  std::vector<Candidate> dead;
  {
    Lease q(impl_->cached("SELECT id, host, pid, writer_token FROM runs WHERE status = 'running'"));
    while (q->step()) {
      Candidate c{q->get_int64(0), {q->get_text(1), q->get_int64(2), q->get_text(3)}};
      if (!is_alive(c.writer)) dead.push_back(std::move(c));
    }
  }
  std::vector<RunId> marked;
  for (const Candidate& c : dead) {
    // Files the writer was still writing: what is on disk now is what there is (hashed before the
    // transaction, which should not hold the write lock for that long).
    struct Partial {
      ArtifactId id;
      std::int64_t size;
      std::string sha256;
    };
    std::vector<Partial> partial;
    {
      Lease q(impl_->cached("SELECT id, path FROM artifacts WHERE run_id = ? AND complete = 0"));
      q->bind(1, c.id);
      while (q->step()) {
        const std::filesystem::path file = q->get_text(1);
        std::error_code ec;
        const auto size = std::filesystem::file_size(file, ec);
        if (ec) continue;  // gone: the row keeps size 0 and no hash
        try {
          partial.push_back(
              {q->get_int64(0), static_cast<std::int64_t>(size), sha256_file_hex(file)});
        } catch (const std::exception&) {  // unreadable: same
        }
      }
    }
    Transaction transaction(impl_->db);
    for (const Partial& p : partial) {
      Lease q(impl_->cached(
          "UPDATE artifacts SET size_bytes = ?, sha256 = ? WHERE id = ? AND complete = 0"));
      q->bind(1, p.size).bind(2, p.sha256).bind(3, p.id);
      q->run();
    }
    // The end time is the last thing the writer committed: a step's end or start, a measurement,
    // an artifact, or the run's start. Nothing later is known to have happened.
    std::string last_utc;
    {
      Lease q(impl_->cached(
          "SELECT MAX(t) FROM ("
          " SELECT start_utc AS t FROM runs WHERE id = ?1"
          " UNION ALL SELECT COALESCE(end_utc, start_utc) FROM steps WHERE run_id = ?1"
          " UNION ALL SELECT recorded_utc FROM measurements WHERE run_id = ?1"
          " UNION ALL SELECT recorded_utc FROM artifacts WHERE run_id = ?1)"));
      q->bind(1, c.id);
      q->step();
      last_utc = q->get_text(0);
    }
    std::string last_step = "no step committed";
    {
      Lease q(impl_->cached(
          "SELECT idx, name, status FROM steps WHERE run_id = ? ORDER BY idx DESC, id DESC "
          "LIMIT 1"));
      q->bind(1, c.id);
      if (q->step()) {
        last_step = "last step " + std::to_string(q->get_int(0)) + " '" + q->get_text(1) + "' (" +
                    q->get_text(2) + ")";
      }
    }
    const std::string reason = "interrupted: writer process " + std::to_string(c.writer.pid) +
                               " on " + c.writer.host + " is gone; " + last_step +
                               "; end time is its last committed record";
    {
      Lease q(impl_->cached(
          "UPDATE steps SET status = 'interrupted', message = ? WHERE run_id = ? AND status = "
          "'running'"));
      q->bind(1, "interrupted: writer process gone before the step finished").bind(2, c.id);
      q->run();
    }
    {
      Lease q(
          impl_->cached("UPDATE runs SET status = 'interrupted', end_utc = ?, reason = ? "
                        "WHERE id = ? AND status = 'running'"));
      q->bind(1, last_utc).bind(2, reason).bind(3, c.id);
      q->run();
      if (impl_->db.changes() > 0) marked.push_back(c.id);
    }
    transaction.commit();
  }
  return marked;
}

ResultsStore open_existing(const std::filesystem::path& path) {
  OpenOptions options;
  options.create_if_missing = false;
  return ResultsStore::open(path, options);
}

std::filesystem::path resolve_database_path(const std::optional<std::string>& flag) {
  if (flag && !flag->empty()) return *flag;
  if (const char* env = std::getenv("HILT_DB"); env != nullptr && *env != '\0') return env;
  return "hilt.db";
}

std::string utc_now() {
  using namespace std::chrono;
  const auto now = system_clock::now();
  const auto ms = duration_cast<milliseconds>(now.time_since_epoch()).count() % 1000;
  const std::time_t seconds = system_clock::to_time_t(now);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char buffer[32];
  const std::size_t n = std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%S", &tm);
  char out[40];
  std::snprintf(out, sizeof out, "%.*s.%03dZ", static_cast<int>(n), buffer, static_cast<int>(ms));
  return out;
}

std::string normalize_utc(std::string_view text) {
  // Shape: YYYY-MM-DD, then optionally [T ]HH:MM, :SS, .f+, Z. Digits where digits belong.
  const auto bad = [&]() -> hilt::InputError {
    return hilt::InputError("invalid date '" + std::string(text) +
                            "' (expected UTC YYYY-MM-DD or YYYY-MM-DDTHH:MM[:SS])");
  };
  std::string s(text);
  if (!s.empty() && (s.back() == 'Z' || s.back() == 'z')) s.pop_back();
  if (s.size() > 10 && s[10] == ' ') s[10] = 'T';
  const std::string_view shape = "dddd-dd-ddTdd:dd:dd";
  if (s.size() < 10) throw bad();
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char expected = i < shape.size() ? shape[i] : (i == shape.size() ? '.' : 'd');
    const bool ok =
        expected == 'd' ? std::isdigit(static_cast<unsigned char>(s[i])) != 0 : s[i] == expected;
    if (!ok) throw bad();
  }
  if (s.size() != 10 && s.size() != 16 && s.size() < 19) throw bad();
  if (s.size() == 20) throw bad();  // a '.' without digits
  const int month = std::stoi(s.substr(5, 2));
  const int day = std::stoi(s.substr(8, 2));
  if (month < 1 || month > 12 || day < 1 || day > 31) throw bad();
  return s;
}

}  // namespace hilt::db

namespace hilt::db {

CheckResult check_database(const std::filesystem::path& path) {
  CheckResult result;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    result.problems.push_back("no such file");
    return result;
  }
  try {
    // Read-only: a check never writes, migrates or recovers anything.
    Database db(path, SQLITE_OPEN_READONLY);
    db.set_busy_timeout(5000);
    result.version = read_user_version(db);
    {
      Statement q(db, "PRAGMA integrity_check");
      while (q.step()) {
        const std::string line = q.get_text(0);
        if (line != "ok") result.problems.push_back("integrity_check: " + line);
      }
    }
    {
      Statement q(db, "PRAGMA foreign_key_check");
      while (q.step()) {
        result.problems.push_back("foreign_key_check: table " + q.get_text(0) + " row " +
                                  std::to_string(q.get_int64(1)) + " refers to a missing row of " +
                                  q.get_text(2));
      }
    }
    if (result.version > schema_version()) {
      result.problems.push_back("schema version " + std::to_string(result.version) +
                                " is newer than this hilt knows (" +
                                std::to_string(schema_version()) + ")");
    }
  } catch (const DbError& e) {
    result.problems.push_back(e.what());
  }
  result.ok = result.problems.empty();
  return result;
}

}  // namespace hilt::db
