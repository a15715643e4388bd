#pragma once
// `hilt sim` serving: the shared world paced to the wall clock times `time_scale`, the unit's
// bytes streamed through its server and the host's commands fed back into the world, until a stop
// is requested or `duration_s` of rig time has passed. Servers of other threads (the turntable's
// Modbus server) command the same world between the steps through SharedWorld::with_world.
#include <atomic>
#include <optional>

#include "sim/shared_world.hpp"
#include "sim/unit_stream_drills.hpp"
#include "sim/unit_stream_server.hpp"

namespace hilt::sim {

struct PacingOptions {
  double time_scale = 1.0;           // rig seconds per wall second, > 0
  std::optional<double> duration_s;  // stop after this much rig time; none: until `stop`
};

// Returns the rig time reached. `stop` is polled at least every 5 ms of wall time (a signal's
// number from ScopedStopSignals, or any non-zero value). `also` (the unit's Modbus server, when
// it has one) gets the unit's bytes too, as the world made them; the stream gets them through
// `drills` (the stream's fault drills, when given), which also says when its line is up.
double run_paced(SharedWorld& shared, UnitStreamServer& stream, const PacingOptions& options,
                 const std::atomic<int>& stop, rins_io::ByteSink* also = nullptr,
                 UnitStreamDrillFilter* drills = nullptr);

}  // namespace hilt::sim
