#pragma once
// Captures made in-process by the simulator (hilt::sim) through the same byte path as a run (codec,
// stream parser), straight into the estimators' series.
#include "estimation/series.hpp"
#include "rins_io/codec.hpp"
#include "rins_io/stream_parser.hpp"
#include "sim/capture_program.hpp"
#include "sim/world.hpp"

namespace hilt::estimation {

// Streams the simulator's bytes through the parser into the estimators' series.
class SeriesSink : public rins_io::ByteSink, rins_io::FrameHandler {
 public:
  SeriesSink() : parser_(*this) {}
  void on_bytes(std::span<const std::uint8_t> bytes) override { parser_.feed(bytes); }
  void on_frame(const rins_io::RawFrame& f) override {
    if (f.id != 0x01 || f.payload.size() != 84) return;
    const rins_io::NavFrame nav = rins_io::decode_nav(f.payload.first<84>());
    builder_.add(rins_io::to_sample(nav, unwrapper_.unwrap(nav.counter)));
  }
  CaptureSeries finish() {
    parser_.finish();
    const rins_io::LinkStats& s = parser_.stats();
    FrameStats stats{s.nav, s.other, s.crc_errors, s.bytes_skipped, s.counter_gaps, 0};
    return std::move(builder_).finish(stats);
  }

 private:
  rins_io::StreamParser parser_;
  rins_io::CounterUnwrapper unwrapper_;
  SeriesBuilder builder_;
};

inline CaptureSeries simulate(const sim::WorldConfig& config, const sim::CaptureProgram& program) {
  sim::World world(config);
  SeriesSink sink;
  sim::run_capture(world, program, sink);
  return sink.finish();
}

}  // namespace hilt::estimation
