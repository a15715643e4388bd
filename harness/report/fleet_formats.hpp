#pragma once
// `hilt history --fleet`: the columns of `hilt history` with the station first, newest first on
// the fleet's time scale (start_at); JSON with the same keys as `hilt history --json` plus uuid,
// station_uuid, start_at, received_at and clock_offset_s.
#include <ostream>
#include <vector>

#include "db/fleet/fleet_queries.hpp"

namespace hilt::report {

void write_fleet_history(std::ostream& out, bool as_json,
                         const std::vector<fleet::FleetRunSummary>& runs);

}  // namespace hilt::report
