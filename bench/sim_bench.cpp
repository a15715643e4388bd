// Simulator throughput. Targets (docs/performance.md):
//  - BM_DefaultScheme: the ICD's default scheme (972 s of rig time) in-process at >= 5000x real
//    time on one core (counter x_realtime per CPU second, next to target_x_realtime).
//  - BM_Capture2h: 4 cycles at each of 1, 6 and 12 deg/s (about 2 h of rig time, 1.45 M NAV
//    frames) written to a capture file in under 4 s.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>

#include "sim/capture_program.hpp"
#include "sim/world.hpp"

namespace {

using namespace hilt::sim;

WorldConfig paper_config() {
  WorldConfig c;  // the ICD's sensor grade
  c.encoder_delay_s = 3.5e-4;
  c.accel_delay_s = 5.2e-4;
  return c;
}

void BM_DefaultScheme(benchmark::State& state) {
  double rig_s = 0;
  for (auto _ : state) {
    World world(paper_config());
    hilt::rins_io::NullSink sink;
    world.command(hilt::rins_io::SetScheme{});  // inner 6 deg/s, 4 cycles, outer 30 deg/s, 180 deg
    world.command(hilt::rins_io::StartScheme{});
    world.advance_to(world.gimbals().scheme_end_s() + World::kCycleS, sink);
    rig_s += world.now();
    benchmark::DoNotOptimize(sink.bytes());
  }
  state.counters["x_realtime"] = benchmark::Counter(rig_s, benchmark::Counter::kIsRate);
  state.counters["target_x_realtime"] = 5000;
  state.counters["cycles/s"] =
      benchmark::Counter(rig_s / World::kCycleS, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DefaultScheme)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_Capture2h(benchmark::State& state) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("hilt_sim_bench_" + std::to_string(::getpid()) + ".rins");
  std::uint64_t frames = 0, bytes = 0;
  for (auto _ : state) {
    World world(paper_config());
    FileSink file(path);
    const CaptureSummary summary = run_capture(world, CaptureProgram{}, file);
    file.close();
    frames += summary.cycles;
    bytes += file.bytes();
  }
  std::filesystem::remove(path);
  state.counters["nav_frames"] =
      benchmark::Counter(static_cast<double>(frames) / static_cast<double>(state.iterations()));
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
}
BENCHMARK(BM_Capture2h)->Unit(benchmark::kSecond)->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
