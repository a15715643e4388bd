// The whole acceptance procedure of version 1.0 (acceptance-1.0: about 2 h 10 min of rig time) on
// the in-process simulated rig, as `hilt run acceptance-1.0` does it: simulation, capture files,
// estimation, compensation, verification, SQLite records. Target: at most 10 s wall
// (docs/performance.md).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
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

}  // namespace

BENCHMARK_MAIN();
