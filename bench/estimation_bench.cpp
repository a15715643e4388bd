// hilt analyze of a 2 h capture (4 cycles at 1, 6 and 12 deg/s: 1.45 M NAV frames, ~130 MB).
// Targets (docs/performance.md; first set at 0.5 s and 256 MB): <= 0.2 s wall and <= 128 MB peak
// RSS for the whole `hilt analyze` process (BM_HiltAnalyzeProcess2h; bench/cli_targets.py measures
// the same on a run's own capture, median of 5). The capture is made once by the synthetic
// generator of the tests, in the system temp folder.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>

#include "estimation/analysis.hpp"
#include "tests/estimation/synthetic_capture.hpp"

extern char** environ;

namespace {

using namespace hilt::estimation;

const std::filesystem::path& capture_2h() {
  static const std::filesystem::path path = [] {
    const auto p = std::filesystem::temp_directory_path() / "hilt_estimation_bench_2h.rins";
    testing::SyntheticOptions o;
    o.cycles = 4;  // 4 cycles at 1, 6, 12 deg/s: 7200 s of rotation
    o.arw_dpsh = 0.0005;
    o.heading_drift_dph = 0.005;
    o.vrw_mps_rts = 5 * 9.80665e-6;
    o.accel_bias_mps2[2] = -20 * 9.80665e-6;
    testing::write_capture(testing::SyntheticCapture(o), p);
    return p;
  }();
  return path;
}

void BM_AnalyzeCapture2h(benchmark::State& state) {
  const auto& path = capture_2h();
  AnalysisResult r;
  for (auto _ : state) {
    r = analyze_capture(path);
    benchmark::DoNotOptimize(r);
  }
  state.counters["frames"] = static_cast<double>(r.frames.nav);
  state.counters["MB"] = static_cast<double>(std::filesystem::file_size(path)) / 1e6;
  state.counters["dt_ge_err_us"] = (r.gyro_encoder ? r.gyro_encoder->delay_s - 3.5e-4 : 1) * 1e6;
  state.counters["dt_ga_err_us"] = (r.gyro_accel ? r.gyro_accel->delay_s - 5.2e-4 : 1) * 1e6;
}
BENCHMARK(BM_AnalyzeCapture2h)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_AnalyzeSeriesOnly2h(benchmark::State& state) {
  const CaptureSeries series = load_series(capture_2h());
  for (auto _ : state) {
    AnalysisResult r = analyze_series(series);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_AnalyzeSeriesOnly2h)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_LoadSeriesOnly2h(benchmark::State& state) {
  for (auto _ : state) {
    CaptureSeries series = load_series(capture_2h());
    benchmark::DoNotOptimize(series);
  }
}
BENCHMARK(BM_LoadSeriesOnly2h)->Unit(benchmark::kMillisecond)->Iterations(3);

// The whole `hilt analyze FILE --json` process: wall time and the child's peak RSS.
void BM_HiltAnalyzeProcess2h(benchmark::State& state) {
  const std::string file = capture_2h().string();
  long max_rss_kb = 0;
  for (auto _ : state) {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    char arg0[] = HILT_EXE, arg1[] = "analyze", arg3[] = "--json";
    std::string arg2 = file;
    char* argv[] = {arg0, arg1, arg2.data(), arg3, nullptr};
    const auto start = std::chrono::steady_clock::now();
    pid_t pid = 0;
    if (posix_spawn(&pid, HILT_EXE, &actions, nullptr, argv, environ) != 0) {
      state.SkipWithError("cannot start " HILT_EXE);
      break;
    }
    int status = 0;
    rusage usage{};
    wait4(pid, &status, 0, &usage);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    posix_spawn_file_actions_destroy(&actions);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      state.SkipWithError("hilt analyze failed");
      break;
    }
    state.SetIterationTime(wall);
    max_rss_kb = std::max(max_rss_kb, usage.ru_maxrss);
  }
  state.counters["peak_rss_MB"] = static_cast<double>(max_rss_kb) / 1024.0;
  state.counters["target_MB"] = 128;
  state.counters["target_ms"] = 200;
}
BENCHMARK(BM_HiltAnalyzeProcess2h)->Unit(benchmark::kMillisecond)->UseManualTime()->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
