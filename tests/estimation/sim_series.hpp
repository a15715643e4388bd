#pragma once
// Captures made in-process by the simulator (hilt::sim) through the same byte path as a run (codec,
// stream parser), straight into the estimators' series.
#include <functional>

#include "estimation/series.hpp"
#include "rins_io/codec.hpp"
#include "rins_io/stream_parser.hpp"
#include "sim/capture_program.hpp"
#include "sim/world.hpp"

namespace hilt::estimation {

// Streams the simulator's bytes through the parser and hands each NAV frame on as a sample.
class NavSampleSink : public rins_io::ByteSink, rins_io::FrameHandler {
 public:
  explicit NavSampleSink(std::function<void(const rins_io::NavSample&)> on_sample)
      : parser_(*this), on_sample_(std::move(on_sample)) {}
  void on_bytes(std::span<const std::uint8_t> bytes) override { parser_.feed(bytes); }
  void on_frame(const rins_io::RawFrame& f) override {
    if (f.id != 0x01 || f.payload.size() != rins_io::kNavPayloadBytes) return;
    const rins_io::NavFrame nav = rins_io::decode_nav(f.payload.first<rins_io::kNavPayloadBytes>());
    on_sample_(rins_io::to_sample(nav, unwrapper_.unwrap(nav.counter)));
  }
  FrameStats finish() {
    parser_.finish();
    const rins_io::LinkStats& s = parser_.stats();
    return {s.nav, s.other, s.crc_errors, s.bytes_skipped, s.counter_gaps, 0};
  }

 private:
  rins_io::StreamParser parser_;
  rins_io::CounterUnwrapper unwrapper_;
  std::function<void(const rins_io::NavSample&)> on_sample_;
};

// The simulator's NAV frames as samples (to edit before they reach the series).
inline std::vector<rins_io::NavSample> simulate_samples(const sim::WorldConfig& config,
                                                        const sim::CaptureProgram& program) {
  sim::World world(config);
  std::vector<rins_io::NavSample> samples;
  NavSampleSink sink([&](const rins_io::NavSample& s) { samples.push_back(s); });
  sim::run_capture(world, program, sink);
  sink.finish();
  return samples;
}

inline CaptureSeries simulate(const sim::WorldConfig& config, const sim::CaptureProgram& program) {
  sim::World world(config);
  SeriesBuilder builder;
  NavSampleSink sink([&](const rins_io::NavSample& s) { builder.add(s); });
  sim::run_capture(world, program, sink);
  const FrameStats stats = sink.finish();
  return std::move(builder).finish(stats);
}

}  // namespace hilt::estimation
