#pragma once
// `hilt sim` serving: the shared worlds paced to the wall clock times `time_scale`, each unit's
// bytes streamed through its server and the host's commands fed back into its world, until a stop
// is requested or `duration_s` of rig time has passed. Servers of other threads (the turntable's
// Modbus server) command the same worlds between the steps through SharedWorld.
#include <atomic>
#include <optional>
#include <vector>

#include "sim/shared_world.hpp"
#include "sim/unit_stream_drills.hpp"
#include "sim/unit_stream_server.hpp"

namespace hilt::sim {

struct PacingOptions {
  double time_scale = 1.0;           // rig seconds per wall second, > 0
  std::optional<double> duration_s;  // stop after this much rig time; none: until `stop`
};

// One unit's links: its serial stream, `also` (its Modbus server, when it has one) gets its bytes
// too, as the world made them; the stream gets them through `drills` (the stream's fault drills,
// when given), which also says when its line is up.
struct PacedUnit {
  UnitStreamServer* stream = nullptr;
  rins_io::ByteSink* also = nullptr;
  UnitStreamDrillFilter* drills = nullptr;
};

// Returns the rig time reached. `stop` is polled at least every 5 ms of wall time (a signal's
// number from ScopedStopSignals, or any non-zero value). units[k] is the world of unit k.
double run_paced(SharedWorld& shared, const std::vector<PacedUnit>& units,
                 const PacingOptions& options, const std::atomic<int>& stop);

// One unit.
inline double run_paced(SharedWorld& shared, UnitStreamServer& stream, const PacingOptions& options,
                        const std::atomic<int>& stop, rins_io::ByteSink* also = nullptr,
                        UnitStreamDrillFilter* drills = nullptr) {
  return run_paced(shared, {PacedUnit{&stream, also, drills}}, options, stop);
}

}  // namespace hilt::sim
