#pragma once
// What the panel shows of fleet replication (docs/fleet.md): whether a central server is
// configured, and the station's outbox as `hilt sync --status --json` prints it (pending runs, last
// success, last error). Read from the station's database: showing it never touches the network.
#include <nlohmann/json.hpp>

#include "db/fleet/fleet_target.hpp"
#include "db/results_store.hpp"

namespace hilt::panel {

// { configured, server, pending, oldest_pending_utc, ok, last_attempt_utc, last_success_utc,
//   last_uploaded, last_error, last_error_utc, station_uuid, target } (docs/panel.md).
nlohmann::json fleet_view(const db::ResultsStore& store,
                          const std::optional<fleet::FleetTarget>& fleet);

}  // namespace hilt::panel
