#include "sim/paced_world.hpp"

#include <algorithm>
#include <chrono>

namespace hilt::sim {
namespace {

// Wake at least once per navigation cycle of wall time, within 1..5 ms.
std::chrono::milliseconds wake_interval(double time_scale) {
  return std::chrono::milliseconds(std::clamp(static_cast<int>(5.0 / time_scale), 1, 5));
}

}  // namespace

double run_paced(SharedWorld& shared, UnitStreamServer& stream, const PacingOptions& options,
                 const std::atomic<int>& stop, rins_io::ByteSink* also,
                 UnitStreamDrillFilter* drills) {
  WorldInput to_world(shared);
  rins_io::VectorSink out;
  std::vector<std::uint8_t> drilled;
  const auto wall_start = std::chrono::steady_clock::now();
  const auto wake = wake_interval(options.time_scale);
  while (stop.load() == 0) {
    const double elapsed_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    double rig_time_s = elapsed_s * options.time_scale;
    if (options.duration_s) rig_time_s = std::min(rig_time_s, *options.duration_s);
    shared.with_world([&](World& w) { w.advance_to(rig_time_s, out); });
    if (drills != nullptr) {
      drilled.clear();
      drills->apply(out.bytes(), drilled);
      stream.set_line_up(drills->line_up(rig_time_s));
      stream.send(drilled);
    } else {
      stream.send(out.bytes());
    }
    if (also != nullptr && !out.bytes().empty()) also->on_bytes(out.bytes());
    out.bytes().clear();
    stream.service(to_world);
    if (options.duration_s && rig_time_s >= *options.duration_s) break;
    stream.wait_for_io(wake);
  }
  rins_io::NullSink
      ignored;  // the last bytes out (best effort); what the host sends now is dropped
  stream.service(ignored);
  return shared.with_world([](World& w) { return w.now(); });
}

}  // namespace hilt::sim
