#include "harness/run/fleet_after_run.hpp"

#include <sstream>

#include "db/fleet/sync.hpp"

namespace hilt::run {

std::optional<std::string> sync_after_run(db::ResultsStore& store,
                                          const std::optional<fleet::FleetTarget>& target,
                                          db::RunId run) {
  if (!target) return std::nullopt;
  std::ostringstream log;
  try {
    fleet::SyncOptions options;
    options.connect.connect_timeout_s = kAfterRunConnectTimeoutS;
    options.connect.application_name = "hilt run";
    const fleet::SyncReport report = fleet::sync(store, *target, options);
    log << "fleet: run " << run << " uploaded to " << report.target;
    if (report.uploaded > 1) log << " (with " << report.uploaded - 1 << " earlier runs)";
    if (report.pending > 0) log << "; " << report.pending << " runs still pending";
  } catch (const std::exception& e) {
    log << "fleet: warning: not uploaded now (the run is recorded here and stays pending; the "
           "next run or `hilt sync` sends it): "
        << e.what();
  }
  return log.str();
}

}  // namespace hilt::run
