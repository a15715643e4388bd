#pragma once
// Helpers of the sim tests: run a world through the one byte path (stream parser) and measure
// levels of the decoded NAV frames over time windows.
#include <cmath>
#include <span>
#include <vector>

#include "core/angles.hpp"
#include "rins_io/byte_sink.hpp"
#include "rins_io/codec.hpp"
#include "rins_io/stream_parser.hpp"
#include "sim/rotations.hpp"
#include "sim/world.hpp"

namespace hilt::sim::test {

struct Frames : rins_io::FrameHandler {
  std::vector<rins_io::NavFrame> nav;
  std::vector<rins_io::ImuFrame> imu;
  std::vector<rins_io::Ack> acks;
  void on_frame(const rins_io::RawFrame& f) override {
    rins_io::Message m;
    if (rins_io::decode(f.id, f.payload, m) != rins_io::DecodeStatus::kOk) return;
    if (auto* n = std::get_if<rins_io::NavFrame>(&m)) nav.push_back(*n);
    if (auto* i = std::get_if<rins_io::ImuFrame>(&m)) imu.push_back(*i);
    if (auto* a = std::get_if<rins_io::Ack>(&m)) acks.push_back(*a);
  }
};

// Parses everything written to it.
class ParsingSink final : public rins_io::ByteSink {
 public:
  void on_bytes(std::span<const std::uint8_t> bytes) override { parser_.feed(bytes); }
  Frames frames;
  const rins_io::LinkStats& stats() const { return parser_.stats(); }

 private:
  rins_io::StreamParser parser_{frames};
};

// State time of a frame: frame j carries the state at (j+1)T (counter_start 0).
inline double state_time_s(const rins_io::NavFrame& f) {
  return (f.counter + 1.0) * World::kCycleS;
}

// Mean of field(frame) over frames with state time in [t0, t1].
template <class Field>
double mean_over(const std::vector<rins_io::NavFrame>& frames, double t0, double t1, Field field) {
  double sum = 0;
  int n = 0;
  for (const rins_io::NavFrame& f : frames) {
    const double t = state_time_s(f);
    if (t >= t0 && t <= t1) {
      sum += field(f);
      ++n;
    }
  }
  return n > 0 ? sum / n : std::nan("");
}

inline double heading_180(const rins_io::NavFrame& f) { return wrap_180(f.heading_deg); }
inline double vel_east(const rins_io::NavFrame& f) { return f.vel_east_mps; }

}  // namespace hilt::sim::test
