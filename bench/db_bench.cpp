// Results database performance (docs/database.md):
//  - 10 000 measurements in one run, each committed on its own: >= 20 000/s with the chosen
//    durability (synchronous=NORMAL in WAL); FULL measured beside it for the record.
//  - the `hilt history` query over 100 000 runs: < 100 ms.
#include <benchmark/benchmark.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "db/results_store.hpp"
#include "db/sqlite.hpp"
#include "harness/report/record_formats.hpp"

namespace {

using namespace hilt::db;
using hilt::judge;
using hilt::Measurement;
using namespace hilt::report;

constexpr int kMeasurementsPerRun = 10000;
constexpr int kHistoryRuns = 100000;
constexpr int kMeasurementsPerHistoryRun = 12;  // about what the acceptance procedure records

// Benchmarks write real files next to the build (the disk matters for durability), not in tmpfs.
std::filesystem::path bench_dir() {
  static const std::filesystem::path dir = [] {
    std::string pattern = (std::filesystem::current_path() / "db-bench-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    return std::filesystem::path(pattern);
  }();
  return dir;
}

RunStart run_start(ResultsStore& store, const std::string& serial) {
  RunStart start;
  start.unit = store.upsert_unit({serial, "RINS-2A"});
  start.station = store.upsert_station({"lab-1", "bench", std::string(64, 'a')});
  start.procedure = store.upsert_procedure({"acceptance", "1.0", std::string(64, 'b'), "text"});
  start.operator_name = "bench";
  return start;
}

void remove_db(const std::filesystem::path& path) {
  for (const char* suffix : {"", "-wal", "-shm"}) {
    std::filesystem::remove(path.string() + suffix);
  }
}

// One iteration: a run of N measurements, each add_measurement its own committed transaction.
// FULL gets fewer (an fsync per commit): the rate is what is compared.
void BM_InsertMeasurementsEachCommitted(benchmark::State& state) {
  const Durability durability = state.range(0) == 0 ? Durability::normal : Durability::full;
  const int count = static_cast<int>(state.range(1));
  const auto path = bench_dir() / "insert.db";
  std::int64_t total = 0;
  for (auto _ : state) {
    state.PauseTiming();
    remove_db(path);
    OpenOptions options;
    options.durability = durability;
    ResultsStore store = ResultsStore::open(path, options);
    const RunId run = store.begin_run(run_start(store, "SN-1"));
    const StepId step = store.begin_step(run, 0, "capture");
    Measurement m{.name = "stair_deg", .value = 0, .unit = "deg", .low = -1e-2, .high = 1e-2};
    state.ResumeTiming();
    for (int i = 0; i < count; ++i) {
      m.value = 7e-4 + i * 1e-9;
      m.verdict = judge(m);
      store.add_measurement(run, step, m);
    }
    total += count;
  }
  state.SetItemsProcessed(total);
  state.SetLabel(durability == Durability::normal ? "synchronous=NORMAL (chosen)"
                                                  : "synchronous=FULL");
  remove_db(path);
}
BENCHMARK(BM_InsertMeasurementsEachCommitted)
    ->Args({0, kMeasurementsPerRun})
    ->Args({1, kMeasurementsPerRun / 10})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();

// 100 000 finished runs over 200 units and 3 months, 12 measurements each, bulk-loaded once.
const std::filesystem::path& history_db() {
  static const std::filesystem::path path = [] {
    const auto file = bench_dir() / "history.db";
    remove_db(file);
    {
      ResultsStore store = ResultsStore::open(file);
      run_start(store, "SN-0");
    }
    sqlite::Database db(file, SQLITE_OPEN_READWRITE);
    db.exec("BEGIN");
    sqlite::Statement unit(db, "INSERT INTO units (serial_number, model) VALUES (?, 'RINS-2A')");
    for (int u = 1; u < 200; ++u) unit.bind(1, "SN-" + std::to_string(u)).run(), unit.reset();
    sqlite::Statement run(
        db,
        "INSERT INTO runs (id, unit_id, station_id, procedure_id, operator, "
        "start_utc, end_utc, status, reason) VALUES (?, ?, 1, 1, 'op', ?, ?, ?, '')");
    sqlite::Statement step(db,
                           "INSERT INTO steps (id, run_id, idx, name, start_utc, end_utc, status) "
                           "VALUES (?, ?, 0, 'estimate', ?, ?, 'passed')");
    sqlite::Statement measurement(
        db,
        "INSERT INTO measurements (run_id, step_id, name, value, unit, low_limit, high_limit, "
        "verdict, recorded_utc) VALUES (?, ?, ?, ?, 's', -2e-3, 2e-3, ?, ?)");
    for (int r = 1; r <= kHistoryRuns; ++r) {
      char start[32];
      // About 1100 runs a day from 2026-09-01: 100 000 runs cover three months.
      const int minute = r * 78 / 60;
      std::snprintf(start, sizeof start, "2026-%02d-%02dT%02d:%02d:00.000Z", 9 + minute / 43200,
                    1 + (minute / 1440) % 30, (minute / 60) % 24, minute % 60);
      const bool failed = r % 17 == 0;
      run.bind(1, r).bind(2, 1 + r % 200).bind(3, start).bind(4, start);
      run.bind(5, failed ? "failed" : "passed").run();
      run.reset();
      step.bind(1, r).bind(2, r).bind(3, start).bind(4, start).run();
      step.reset();
      for (int m = 0; m < kMeasurementsPerHistoryRun; ++m) {
        measurement.bind(1, r).bind(2, r).bind(3, "m" + std::to_string(m)).bind(4, 3.5e-4);
        measurement.bind(5, failed && m == 0 ? "fail" : "pass").bind(6, start).run();
        measurement.reset();
      }
    }
    db.exec("COMMIT");
    db.exec("ANALYZE");
    return file;
  }();
  return path;
}

// The query of `hilt history` as the command runs it: rows streamed, one RunSummary reused.
void run_history(benchmark::State& state, const HistoryFilter& filter) {
  ResultsStore store = open_existing(history_db());
  std::size_t rows = 0;
  for (auto _ : state) {
    rows = 0;
    store.for_each_run(filter, [&](const RunSummary& r) {
      benchmark::DoNotOptimize(r.id);
      ++rows;
    });
  }
  state.counters["rows"] = static_cast<double>(rows);
}

void BM_HistoryAll100kRuns(benchmark::State& state) { run_history(state, {}); }
void BM_HistoryNewest50(benchmark::State& state) { run_history(state, {.limit = 50}); }
void BM_HistoryOneUnit(benchmark::State& state) { run_history(state, {.unit_serial = "SN-42"}); }
void BM_HistoryFailedSinceNovember(benchmark::State& state) {
  run_history(state, {.status = hilt::RunStatus::kFailed, .since_utc = "2026-11-01"});
}
BENCHMARK(BM_HistoryAll100kRuns)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HistoryNewest50)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HistoryOneUnit)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HistoryFailedSinceNovember)->Unit(benchmark::kMillisecond);

// The whole `hilt history` output for 100 000 runs (query + text formatting) to /dev/null.
void BM_HistoryAllFormatted(benchmark::State& state) {
  ResultsStore store = open_existing(history_db());
  std::ofstream null("/dev/null");
  for (auto _ : state) write_history(null, false, store, {});
}
// The vector-returning API (copies every row into a RunSummary).
void BM_HistoryAllAsVector(benchmark::State& state) {
  ResultsStore store = open_existing(history_db());
  for (auto _ : state) benchmark::DoNotOptimize(store.history().size());
}
BENCHMARK(BM_HistoryAllAsVector)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HistoryAllFormatted)->Unit(benchmark::kMillisecond);

void BM_ShowOneRun(benchmark::State& state) {
  ResultsStore store = open_existing(history_db());
  for (auto _ : state) benchmark::DoNotOptimize(store.run(kHistoryRuns / 2));
}
BENCHMARK(BM_ShowOneRun)->Unit(benchmark::kMicrosecond);

// 1.2 million rows of CSV.
void BM_ExportCsvAll(benchmark::State& state) {
  ResultsStore store = open_existing(history_db());
  std::ofstream null("/dev/null");
  std::size_t rows = 0;
  for (auto _ : state) rows = write_export(null, ExportFormat::csv, store, {});
  state.SetItemsProcessed(static_cast<std::int64_t>(rows) * state.iterations());
}
BENCHMARK(BM_ExportCsvAll)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (std::getenv("HILT_BENCH_KEEP") == nullptr) std::filesystem::remove_all(bench_dir());
  return 0;
}
