#pragma once
// The fleet upload after a run ends (the local record first): the run is recorded, reported and
// printed first; then, when a fleet server is named, every run it has not acknowledged is sent. A
// server that cannot be reached costs a warning and at most the connect timeout, never the run: the
// run stays pending in the station's database for the next run or `hilt sync`.
#include <optional>
#include <string>

#include "db/fleet/fleet_target.hpp"
#include "db/results_store.hpp"

namespace hilt::run {

// How long a run's end waits for an unreachable server (per address).
inline constexpr int kAfterRunConnectTimeoutS = 5;

// Syncs when `target` is set and returns the line for the station's log (uploaded, or the warning).
// Never throws.
std::optional<std::string> sync_after_run(db::ResultsStore& store,
                                          const std::optional<fleet::FleetTarget>& target,
                                          db::RunId run);

}  // namespace hilt::run
