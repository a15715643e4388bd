#pragma once
// Replication of a station's finished runs to the central PostgreSQL (the local
// record first, the fleet after). Every run that has ended (passed, failed, aborted, error,
// interrupted) and that the server has not acknowledged is uploaded whole — run, steps,
// measurements with limits and verdicts, traceability, artifact metadata — in one transaction,
// keyed by its UUID with INSERT ... ON CONFLICT DO NOTHING, and acknowledged in the station's
// database only after the server committed. A sync killed between the two uploads it again the
// next time, and the server keeps one copy. See docs/fleet.md.
#include <chrono>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "db/fleet/fleet_error.hpp"
#include "db/fleet/fleet_target.hpp"
#include "db/fleet/pg.hpp"
#include "db/results_store.hpp"

namespace hilt::fleet {

struct SyncOptions {
  std::size_t runs_per_transaction = 100;  // every run is whole in one transaction; 100 share one
  pg::ConnectOptions connect{};
  // The station's clock (for its offset from the server's); a test gives a wrong one.
  std::function<std::chrono::system_clock::time_point()> station_clock = [] {
    return std::chrono::system_clock::now();
  };
  // Called after each committed transaction with the runs uploaded so far and the total.
  std::function<void(std::size_t done, std::size_t total)> progress{};
};

// A station clock within this of the server's is taken as right: the run's own times are kept.
inline constexpr double kClockToleranceS = 2.0;

struct SyncReport {
  std::size_t uploaded = 0;           // runs the server acknowledged in this sync
  std::size_t already_there = 0;      // of them, runs the server had already (nothing changed)
  std::size_t pending = 0;            // runs still waiting afterwards
  double clock_offset_s = 0;          // server minus station, as measured
  double clock_offset_applied_s = 0;  // 0 when within kClockToleranceS
  // Runs the server refused one by one (e.g. a hand-edited time it cannot read), with the reason;
  // they stay pending and the others are uploaded.
  std::vector<std::string> refused{};
  std::string target{};  // the server, without password
};

// Uploads the outbox. Throws FleetError when the server cannot be reached, refuses the
// credentials or has a newer central schema (nothing local changed but the sync status), or when
// the connection is lost (what was committed before is acknowledged; the rest stays pending).
// Every outcome is recorded for `hilt sync --status`.
SyncReport sync(db::ResultsStore& store, const FleetTarget& target,
                const SyncOptions& options = {});

}  // namespace hilt::fleet
