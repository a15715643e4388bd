// Fleet replication performance (docs/fleet.md), against a real PostgreSQL 15 on loopback started
// here (durable: fsync on, as shipped):
//  - sync of 10 000 runs x 40 measurements from one station into an empty central database:
//    runs/s (aim >= 500);
//  - an already-synced sync (nothing to send: connect, schema check, clock, station row, outbox):
//    aim <= 50 ms;
//  - `hilt trend` over 100 000 runs on the central database (connect, schema check, query, chart,
//    text): aim <= 200 ms.
#include <benchmark/benchmark.h>
#include <stdlib.h>

#include <filesystem>
#include <memory>
#include <sstream>
#include <string>

#include "db/fleet/central_schema.hpp"
#include "db/fleet/fleet_queries.hpp"
#include "db/fleet/sync.hpp"
#include "db/results_store.hpp"
#include "db/trend.hpp"
#include "harness/report/trend_formats.hpp"
#include "tests/support/postgres_server.hpp"

namespace {

using namespace hilt;

constexpr int kSyncRuns = 10000;
constexpr int kMeasurementsPerRun = 40;
constexpr int kTrendRuns = 100000;

std::filesystem::path bench_dir() {
  static const std::filesystem::path dir = [] {
    std::string pattern = (std::filesystem::current_path() / "fleet-bench-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    return std::filesystem::path(pattern);
  }();
  return dir;
}

testing::PostgresServer& server() {
  static const std::unique_ptr<testing::PostgresServer> s = [] {
    auto made = std::make_unique<testing::PostgresServer>(testing::PostgresServer::Options{true});
    ::setenv("PGPASSFILE", made->pgpass_file().c_str(), 1);
    return made;
  }();
  return *s;
}

fleet::FleetTarget fresh_target(const std::string& name) {
  static int counter = 0;
  const std::string database = name + "_" + std::to_string(counter++);
  server().create_database(database);
  return {server().url(database), "bench"};
}

// A station database with kSyncRuns finished runs of kMeasurementsPerRun measurements in two
// steps, made once; each iteration syncs a copy.
const std::filesystem::path& station_template() {
  static const std::filesystem::path path = [] {
    const auto p = bench_dir() / "station.db";
    db::ResultsStore store = db::ResultsStore::open(p);
    db::RunStart start;
    start.station = store.upsert_station({"lab-1", "bench", std::string(64, 'a')});
    start.procedure = store.upsert_procedure({"acceptance", "1.0", std::string(64, 'b'), "text"});
    start.operator_name = "bench";
    for (int r = 0; r < kSyncRuns; ++r) {
      start.unit = store.upsert_unit({"SN-" + std::to_string(r), "RINS-2A"});
      const db::RunId run = store.begin_run(start);
      for (int s = 0; s < 2; ++s) {
        const db::StepId step = store.begin_step(run, s, s == 0 ? "estimate" : "verify");
        for (int m = 0; m < kMeasurementsPerRun / 2; ++m) {
          hilt::Measurement x{.name = "m" + std::to_string(m),
                              .value = 3e-4 + 1e-7 * (r % 13),
                              .unit = "s",
                              .low = -2e-3,
                              .high = 2e-3,
                              .std_error = 1e-6};
          x.verdict = hilt::judge(x);
          store.add_measurement(run, step, x);
        }
        store.finish_step(step, StepStatus::kPassed, "");
      }
      store.add_artifact(run, {"capture", "runs/" + std::to_string(r) + "/capture.rins", 123456,
                               std::string(64, 'e')});
      store.finish_run(run, RunStatus::kPassed, "");
    }
    return p;
  }();
  return path;
}

std::filesystem::path copy_station(const std::string& name) {
  const auto& from = station_template();
  const auto to = bench_dir() / name;
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(to.string() + suffix);
  std::filesystem::copy_file(from, to);
  return to;
}

void BM_SyncIntoEmptyCentral(benchmark::State& state) {
  station_template();
  std::int64_t runs = 0;
  for (auto _ : state) {
    state.PauseTiming();
    const auto path = copy_station("sync.db");
    db::ResultsStore store = db::ResultsStore::open(path);
    const fleet::FleetTarget target = fresh_target("bench_sync");
    state.ResumeTiming();
    const fleet::SyncReport report = fleet::sync(store, target);
    if (report.uploaded != static_cast<std::size_t>(kSyncRuns)) state.SkipWithError("not all sent");
    runs += static_cast<std::int64_t>(report.uploaded);
  }
  state.SetItemsProcessed(runs);
  state.SetLabel("runs/s; " + std::to_string(kMeasurementsPerRun) + " measurements per run");
}
BENCHMARK(BM_SyncIntoEmptyCentral)->Unit(benchmark::kMillisecond)->Iterations(2)->UseRealTime();

void BM_SyncNothingPending(benchmark::State& state) {
  const auto path = copy_station("synced.db");
  db::ResultsStore store = db::ResultsStore::open(path);
  const fleet::FleetTarget target = fresh_target("bench_synced");
  fleet::sync(store, target);
  for (auto _ : state) {
    const fleet::SyncReport report = fleet::sync(store, target);
    if (report.uploaded != 0) state.SkipWithError("something was pending");
  }
  state.SetLabel("10 000 runs acknowledged, nothing to send");
}
BENCHMARK(BM_SyncNothingPending)->Unit(benchmark::kMillisecond)->UseRealTime();

// 100 000 runs on the central server, made there by SQL (dt_ge_s in two steps and 10 others per
// run, 5 stations, 3 models); one trend as `hilt trend dt_ge_s --fleet --step estimate` reads it.
fleet::FleetTarget trend_central() {
  static const fleet::FleetTarget target = [] {
    fleet::FleetTarget t = fresh_target("bench_trend");
    fleet::pg::Connection c(t);
    fleet::ensure_central_schema(c, fleet::SchemaUse::write);
    c.exec(R"sql(
      INSERT INTO hilt.stations (uuid, name)
        SELECT ('00000000-0000-7000-8000-00000000000' || s)::uuid, 'lab-' || s
        FROM generate_series(1, 5) s;
      INSERT INTO hilt.procedures (name, version, sha256, text)
        VALUES ('acceptance', '1.0', repeat('b', 64), 'text');
      INSERT INTO hilt.runs (uuid, station_uuid, station_run_id, station_name, station_description,
          station_config_sha256, unit_serial, unit_model, procedure_id, operator,
          software_version, git_hash, host, pid, start_utc, end_utc, clock_offset_s, start_at,
          status, reason, pass_count, fail_count, none_count)
        SELECT md5(r::text)::uuid,
          ('00000000-0000-7000-8000-00000000000' || (1 + r % 5))::uuid, r, 'lab-' || (1 + r % 5),
          'bench', repeat('a', 64), 'SN-' || r, 'RINS-' || (r % 3), 1, 'bench', '0.1.0', 'x',
          'host', 1, t, t + interval '2 hours', 0, t, 'passed', '', 12, 0, 0
        FROM generate_series(1, 100000) r,
          LATERAL (SELECT timestamptz '2026-01-01' + r * interval '5 minutes' AS t) tt;
      INSERT INTO hilt.steps (run_uuid, idx, name, start_utc, status, message)
        SELECT uuid, s, CASE s WHEN 0 THEN 'estimate' ELSE 'verify' END, start_utc, 'passed', ''
        FROM hilt.runs, generate_series(0, 1) s;
      INSERT INTO hilt.measurements (run_uuid, local_id, step_idx, step_name, start_at,
          station_name, unit_serial, unit_model, station_run_id, name, value, unit, low_limit,
          high_limit, std_error, verdict, recorded_utc)
        SELECT uuid, station_run_id * 100 + m, CASE WHEN m = 11 THEN 1 ELSE 0 END,
          CASE WHEN m = 11 THEN 'verify' ELSE 'estimate' END, start_at, station_name,
          unit_serial, unit_model, station_run_id,
          CASE WHEN m IN (0, 11) THEN 'dt_ge_s' ELSE 'm' || m END,
          3e-4 + 1e-6 * sin(station_run_id), 's', -2e-3, 2e-3, 1e-6, 'pass', start_utc
        FROM hilt.runs, generate_series(0, 11) m;
    )sql");
    // As a server looks after autovacuum has been by (it does for inserts): the trend's index
    // is read without visiting the table.
    c.exec("VACUUM ANALYZE hilt.runs");
    c.exec("VACUUM ANALYZE hilt.measurements");
    return t;
  }();
  return target;
}

void BM_FleetTrend100kRuns(benchmark::State& state) {
  const fleet::FleetTarget target = trend_central();
  std::size_t points = 0;
  for (auto _ : state) {
    fleet::pg::Connection c(target);
    fleet::ensure_central_schema(c, fleet::SchemaUse::read);
    db::TrendFilter filter{.measurement = "dt_ge_s", .step = "estimate"};
    const db::Trend trend = db::make_trend(fleet::fleet_trend_points(c, filter), filter, "fleet");
    std::ostringstream out;
    report::write_trend_text(out, trend);
    points = trend.points.size();
    benchmark::DoNotOptimize(out.str().size());
  }
  if (points != static_cast<std::size_t>(kTrendRuns)) state.SkipWithError("not every run");
  state.SetLabel(std::to_string(points) + " points");
}
BENCHMARK(BM_FleetTrend100kRuns)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
