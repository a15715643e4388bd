#pragma once
// Reading the central server: `hilt history --fleet` and `hilt trend --fleet`. Read-only; the
// server's schema must be the one this hilt knows (ensure_central_schema, SchemaUse::read).
#include <optional>
#include <string>
#include <vector>

#include "db/fleet/pg.hpp"
#include "db/records.hpp"
#include "db/trend.hpp"

namespace hilt::fleet {

struct FleetHistoryFilter {
  std::optional<std::string> station{};  // station name or UUID
  std::optional<std::string> unit_serial{};
  std::optional<RunStatus> status{};
  std::optional<std::string> since_utc{};   // compared with start_at
  bool marginal_only = false;               // passed runs with a marginal measurement
  std::optional<std::string> batch_uuid{};  // the runs of one batch (its UUID or a prefix)
  std::size_t limit = 0;                    // 0: all
};

// One run on the server: the fields of `hilt history` (summary.id is the run's number on its
// station, summary.start_utc the station's clock) and where and when it is on the fleet's scale.
struct FleetRunSummary {
  db::RunSummary summary{};
  std::string uuid{};
  std::string station_uuid{};
  std::string start_at{};     // start on the server's time scale: the fleet's order
  std::string received_at{};  // when the server committed it
  double clock_offset_s = 0;  // applied to the station's times
};

// Newest first by start_at.
std::vector<FleetRunSummary> fleet_history(pg::Connection& connection,
                                           const FleetHistoryFilter& filter);

// The measurement over the fleet's runs in start_at order (NaN values left out).
std::vector<db::TrendPoint> fleet_trend_points(pg::Connection& connection,
                                               const db::TrendFilter& filter);
// Every measurement name on the server, sorted.
std::vector<std::string> fleet_measurement_names(pg::Connection& connection);

}  // namespace hilt::fleet
