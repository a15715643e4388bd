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

double run_paced(SharedWorld& shared, const std::vector<PacedUnit>& units,
                 const PacingOptions& options, const std::atomic<int>& stop) {
  std::vector<WorldInput> to_world;
  for (std::size_t k = 0; k < units.size(); ++k) to_world.emplace_back(shared, k);
  std::vector<rins_io::VectorSink> out(units.size());
  std::vector<std::uint8_t> drilled;
  const auto wall_start = std::chrono::steady_clock::now();
  const auto wake = wake_interval(options.time_scale);
  while (stop.load() == 0) {
    const double elapsed_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    double rig_time_s = elapsed_s * options.time_scale;
    if (options.duration_s) rig_time_s = std::min(rig_time_s, *options.duration_s);
    // Every unit to the same rig time under one lock: the table's copies stay one table.
    std::size_t k = 0;
    shared.with_each([&](World& w) { w.advance_to(rig_time_s, out[k++]); });
    for (std::size_t u = 0; u < units.size(); ++u) {
      const PacedUnit& unit = units[u];
      std::vector<std::uint8_t>& bytes = out[u].bytes();
      if (unit.drills != nullptr) {
        drilled.clear();
        unit.drills->apply(bytes, drilled);
        unit.stream->set_line_up(unit.drills->line_up(rig_time_s));
        unit.stream->send(drilled);
      } else {
        unit.stream->send(bytes);
      }
      if (unit.also != nullptr && !bytes.empty()) unit.also->on_bytes(bytes);
      bytes.clear();
      unit.stream->service(to_world[u]);
    }
    if (options.duration_s && rig_time_s >= *options.duration_s) break;
    // The first unit's stream wakes the loop on its host's bytes; the others' are serviced at the
    // next turn, at most `wake` later.
    units.front().stream->wait_for_io(wake);
  }
  rins_io::NullSink
      ignored;  // the last bytes out (best effort); what the hosts send now is dropped
  for (const PacedUnit& unit : units) unit.stream->service(ignored);
  return shared.with_world([](World& w) { return w.now(); });
}

}  // namespace hilt::sim
