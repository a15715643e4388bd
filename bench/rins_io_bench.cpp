// Parser throughput: MB/s and frames/s on a NAV stream (target: >= 300 MB/s on one core).
#include <benchmark/benchmark.h>

#include <vector>

#include "rins_io/codec.hpp"
#include "rins_io/stream_parser.hpp"

namespace {

struct CountingHandler : hilt::rins::FrameHandler {
  std::uint64_t frames = 0;
  void on_frame(const hilt::rins::RawFrame&) override { ++frames; }
};

void BM_ParseNavStream(benchmark::State& state) {
  std::vector<std::uint8_t> bytes;
  for (std::uint32_t i = 0; i < 20000; ++i) {
    hilt::rins::encode(hilt::rins::NavFrame{.counter = i, .heading_deg = i * 1e-3}, bytes);
  }
  const auto chunk = static_cast<std::size_t>(state.range(0));
  CountingHandler handler;
  for (auto _ : state) {
    hilt::rins::StreamParser parser(handler);
    for (std::size_t i = 0; i < bytes.size(); i += chunk) {
      parser.feed(std::span(bytes).subspan(i, std::min(chunk, bytes.size() - i)));
    }
    parser.finish();
    benchmark::DoNotOptimize(parser.stats());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 20000, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ParseNavStream)->Arg(64)->Arg(4096)->Arg(1 << 20);

}  // namespace

BENCHMARK_MAIN();
