// rins_io throughput (target: parser >= 300 MB/s on one core; `hilt analyze` of a 130 MB capture
// in 0.5 s in all):
//  - BM_Crc*: CRC-16/CCITT-FALSE through Boost.CRC's byte table vs the slicing-by-8 tables, on a
//    NAV frame's 86 covered bytes and on 64 KiB;
//  - BM_ParseNavStream: the stream parser on a NAV stream fed in chunks of 64 B, 4 KiB, 1 MiB;
//  - BM_ParseFaultsSample: the parser on the shared faults sample (garbage, CRC errors, IMU);
//  - BM_ReadNavCapture: read_nav_capture() of a 130 MB capture file (mmap, decode, NavSample).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <vector>

#include "rins_io/capture_reader.hpp"
#include "rins_io/codec.hpp"
#include "rins_io/stream_parser.hpp"

namespace {

using hilt::rins_io::NavFrame;

struct CountingHandler : hilt::rins_io::FrameHandler {
  std::uint64_t frames = 0;
  void on_frame(const hilt::rins_io::RawFrame&) override { ++frames; }
};

std::vector<std::uint8_t> nav_stream(std::uint32_t frames) {
  std::vector<std::uint8_t> bytes;
  bytes.reserve(frames * 90u);
  for (std::uint32_t i = 0; i < frames; ++i) {
    hilt::rins_io::encode(NavFrame{.counter = i, .heading_deg = i * 1e-3, .inner_counts = i * 977u},
                          bytes);
  }
  return bytes;
}

std::vector<std::uint8_t> random_bytes(std::size_t n) {
  std::mt19937 rng(7);
  std::vector<std::uint8_t> out(n);
  for (auto& b : out) b = static_cast<std::uint8_t>(rng());
  return out;
}

template <std::uint16_t (*Crc)(std::span<const std::uint8_t>) noexcept>
void BM_Crc(benchmark::State& state) {
  const auto bytes = random_bytes(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    benchmark::DoNotOptimize(Crc(bytes));
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
}
void BM_CrcBoost(benchmark::State& state) { BM_Crc<hilt::rins_io::crc16_ccitt_false_boost>(state); }
void BM_Crc16(benchmark::State& state) { BM_Crc<hilt::rins_io::crc16_ccitt_false>(state); }
BENCHMARK(BM_CrcBoost)->Arg(86)->Arg(1 << 16);
BENCHMARK(BM_Crc16)->Arg(86)->Arg(1 << 16);

void BM_ParseNavStream(benchmark::State& state) {
  constexpr std::uint32_t kFrames = 20000;
  const auto bytes = nav_stream(kFrames);
  const auto chunk = static_cast<std::size_t>(state.range(0));
  CountingHandler handler;
  for (auto _ : state) {
    hilt::rins_io::StreamParser parser(handler);
    for (std::size_t i = 0; i < bytes.size(); i += chunk) {
      parser.feed(std::span(bytes).subspan(i, std::min(chunk, bytes.size() - i)));
    }
    parser.finish();
    benchmark::DoNotOptimize(parser.stats());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations()) * kFrames,
                                                  benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ParseNavStream)->Arg(64)->Arg(4096)->Arg(1 << 20);

void BM_ParseFaultsSample(benchmark::State& state) {
  const std::filesystem::path file = std::filesystem::path(HILT_SAMPLES_DIR) / "faults-12dps.rins";
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    state.SkipWithError("shared samples not found");
    return;
  }
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  CountingHandler handler;
  std::uint64_t frames = 0;
  for (auto _ : state) {
    hilt::rins_io::StreamParser parser(handler);
    parser.feed(bytes);
    parser.finish();
    frames += parser.stats().nav + parser.stats().other;
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ParseFaultsSample);

// A 130 MB capture (1.44 million NAV frames, 2 h at 200 Hz) decoded to NavSamples from disk.
void BM_ReadNavCapture(benchmark::State& state) {
  const auto file = std::filesystem::temp_directory_path() / "hilt_rins_io_bench_130MB.rins";
  constexpr std::uint32_t kFrames = 1'444'444;  // 130 MB at 90 bytes per frame
  {
    const auto bytes = nav_stream(kFrames);
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
  }
  std::uint64_t bytes = 0;
  for (auto _ : state) {
    const auto capture = hilt::rins_io::read_nav_capture(file);
    bytes = capture.stats.bytes;
    benchmark::DoNotOptimize(capture.samples.data());
  }
  std::filesystem::remove(file);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations()) * kFrames,
                                                  benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ReadNavCapture)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
