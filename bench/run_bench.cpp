// The whole acceptance procedure of version 1.0 (acceptance-1.0: about 2 h 10 min of rig time) on
// the in-process simulated rig, as `hilt run acceptance-1.0` does it: simulation, capture files,
// estimation, compensation, verification, SQLite records. Target: at most 10 s wall
// (docs/performance.md).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <mutex>
#include <sstream>

#include "harness/run/run_job.hpp"
#include "procedures/loader.hpp"
#include "procedures/scheme_timing.hpp"

namespace {

void BM_AcceptanceOnSimRig(benchmark::State& state) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("hilt_run_bench_" + std::to_string(::getpid()));
  int exit_code = -1;
  for (auto _ : state) {
    state.PauseTiming();
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    hilt::run::RunRequest request;
    request.procedure = "acceptance-1.0";
    request.db_path = dir / "hilt.db";
    hilt::run::RunEvents quiet;
    state.ResumeTiming();
    const auto outcome = hilt::run::run_job(request, quiet);
    exit_code = outcome.result.status == hilt::RunStatus::kPassed ? 0 : 1;
  }
  std::filesystem::remove_all(dir);
  state.counters["exit_code"] = exit_code;
  double rig_s = 0;
  for (const auto& step : hilt::procedures::resolve_procedure("acceptance-1.0").steps)
    rig_s += hilt::procedures::step_duration_s(step);
  state.counters["rig_s"] = rig_s;
}
BENCHMARK(BM_AcceptanceOnSimRig)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(2);

// The rig time of a run: the NAV-counter time of each of its steps, summed.
struct RigTime final : hilt::run::RunEvents {
  void step_finished(const hilt::procedures::ProgressUpdate& u, hilt::StepStatus,
                     const std::string&) override {
    rig_s += u.done_s;
  }
  double rig_s = 0;
};

// A batch of N units of the ICD grade on one simulated table (docs/batch.md), the shipped
// acceptance procedure: the batch's table time is its slowest run's rig time (the runs meet at
// every table step), and table time per unit that over N. Targets (docs/performance.md): table
// time per unit <= 10 min with 4 sockets; wall <= 2.5x the single unit's on 2 cores.
void BM_BatchAcceptanceOnSimRig(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("hilt_batch_bench_" + std::to_string(::getpid()));
  double table_s = 0;
  int passed = 0;
  for (auto _ : state) {
    state.PauseTiming();
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    hilt::run::RunRequest request;
    request.procedure = "acceptance";
    request.sim_units = static_cast<int>(n);
    request.db_path = dir / "hilt.db";
    std::map<std::string, RigTime> faces;
    std::mutex m;
    state.ResumeTiming();
    const hilt::run::BatchOutcome batch =
        hilt::run::run_batch(request, [&](const hilt::run::SocketFace& f) -> hilt::run::RunEvents& {
          const std::lock_guard<std::mutex> lock(m);
          return faces[f.socket];
        });
    state.PauseTiming();
    table_s = 0;
    for (const auto& [socket, face] : faces) table_s = std::max(table_s, face.rig_s);
    passed = 0;
    for (const auto& r : batch.runs) passed += r.result.status == hilt::RunStatus::kPassed;
    state.ResumeTiming();
  }
  std::filesystem::remove_all(dir);
  state.counters["units"] = static_cast<double>(n);
  state.counters["passed"] = passed;
  state.counters["table_min"] = table_s / 60;
  state.counters["table_min_per_unit"] = table_s / 60 / static_cast<double>(n);
}
BENCHMARK(BM_BatchAcceptanceOnSimRig)
    ->Arg(1)
    ->Arg(4)
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
