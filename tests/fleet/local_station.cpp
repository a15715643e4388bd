#include "tests/fleet/local_station.hpp"

#include "db/utc_time.hpp"
#include "tests/fleet/fleet_server.hpp"

namespace hilt::fleet::testing {

std::string utc_text(std::chrono::system_clock::time_point t) {
  using namespace std::chrono;
  return db::utc_text_from_unix_ms(duration_cast<milliseconds>(t.time_since_epoch()).count());
}

LocalStation::LocalStation() : store_(db::ResultsStore::open(path_)) {}

db::RunId LocalStation::add_run(const RunSpec& spec) {
  db::RunStart start;
  start.unit = store_.upsert_unit({spec.serial, spec.model});
  start.station = store_.upsert_station({spec.station, "test station", std::string(64, 'c')});
  start.procedure = store_.upsert_procedure(
      {"acceptance", "1.0", std::string(64, 'd'), "name: acceptance\nversion: 1.0\n"});
  start.operator_name = "tester";
  start.software_version = "0.1.0";
  start.git_hash = "abcdef012345";
  start.start_utc = spec.start_utc;
  start.batch_uuid = spec.batch_uuid;
  start.socket = spec.socket;
  const db::RunId run = store_.begin_run(start);
  const std::string t = spec.start_utc;  // steps at the run's start (or now)
  const db::StepId estimate = store_.begin_step(run, 0, "estimate asynchronies", t);
  auto add = [&](db::StepId step, std::string name, double value, double limit,
                 std::optional<double> marginal = std::nullopt) {
    hilt::Measurement m{.name = std::move(name),
                        .value = value,
                        .unit = "s",
                        .low = -limit,
                        .high = limit,
                        .std_error = 1e-6};
    if (marginal) {
      m.marginal_low = -*marginal;
      m.marginal_high = *marginal;
    }
    m.verdict = hilt::judge(m);
    store_.add_measurement(run, step, m);
  };
  add(estimate, "dt_ge_s", spec.dt_ge_s, 2e-3, spec.dt_ge_marginal_s);
  add(estimate, "dt_ga_s", 5.2e-4, 2e-3);
  hilt::Measurement linear{.name = "linear", .value = 1, .expected = true};
  linear.verdict = hilt::judge(linear);
  store_.add_measurement(run, estimate, linear);
  for (int i = 0; i < spec.extra_measurements; ++i)
    store_.add_measurement(
        run, estimate, {.name = "stair_" + std::to_string(i), .value = i * 1e-3, .unit = "deg"});
  store_.finish_step(estimate, StepStatus::kPassed, "", t);
  const db::StepId verify = store_.begin_step(run, 1, "verify after compensation", t);
  add(verify, "dt_ge_s", spec.dt_ge_s * 0.01, 1e-5);
  store_.finish_step(verify, StepStatus::kPassed, "", t);
  store_.add_artifact(run, {"capture", "hilt-runs/run-" + std::to_string(run) + "/capture.rins",
                            123456, std::string(64, 'e')});
  if (spec.status != RunStatus::kRunning) store_.finish_run(run, spec.status, "", t);
  return run;
}

std::int64_t LocalStation::count(const std::string& sql) {
  db::sqlite::Database db(path_, SQLITE_OPEN_READONLY);
  db::sqlite::Statement q(db, sql);
  q.step();
  return q.get_int64(0);
}

std::string LocalStation::snapshot() {
  db::sqlite::Database db(path_, SQLITE_OPEN_READONLY);
  std::string text;
  for (const char* sql :
       {"SELECT * FROM runs ORDER BY id", "SELECT * FROM steps ORDER BY id",
        "SELECT * FROM measurements ORDER BY id", "SELECT * FROM artifacts ORDER BY id",
        "SELECT * FROM station_identity"}) {
    db::sqlite::Statement q(db, sql);
    const int columns = q.column_count();
    while (q.step()) {
      for (int c = 0; c < columns; ++c) text += q.get_text(c) + "|";
      text += '\n';
    }
  }
  return text;
}

void LocalStation::forget_acknowledgements() {
  db::sqlite::Database db(path_, SQLITE_OPEN_READWRITE);
  db.exec("UPDATE runs SET fleet_synced_utc = NULL");
}

pg::Connection connect(const std::string& database) {
  return pg::Connection({server()->url(database), "test"});
}

std::int64_t central_count(const std::string& database, const std::string& sql) {
  return connect(database).exec(sql).get_int64(0, 0);
}

}  // namespace hilt::fleet::testing
