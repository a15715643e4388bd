// hilt sync [--status]: upload the runs the fleet server has not acknowledged, or show the outbox.
#include <unistd.h>

#include <iostream>
#include <memory>

#include "db/fleet/sync.hpp"
#include "db/results_store.hpp"
#include "harness/cli/command.hpp"
#include "harness/cli/terminal/defaults.hpp"
#include "harness/report/record_formats.hpp"
#include "harness/station/station.hpp"

namespace hilt::cli {
namespace {

struct SyncCommandOptions {
  std::optional<std::string> db;
  std::optional<std::string> station;
  std::optional<std::string> fleet_url;
  bool status = false;
  bool json = false;
  int connect_timeout_s = 10;
};

int show_status(db::ResultsStore& store, bool as_json) {
  const db::FleetSyncStatus status = store.fleet_sync_status();
  if (as_json) {
    std::cout << report::sync_status_json(status) << '\n';
  } else {
    std::cout << "database " << store.path().string() << ", ";
    report::write_sync_status_text(std::cout, status);
  }
  return terminal::kExitOk;
}

int run_sync(db::ResultsStore& store, const SyncCommandOptions& o) {
  std::string station_url;
  if (o.station) station_url = station::load_station(*o.station).fleet_url;
  const fleet::FleetTarget target =
      terminal::require_fleet_target(o.fleet_url, station_url, o.station.value_or(""));
  fleet::SyncOptions options;
  options.connect.connect_timeout_s = o.connect_timeout_s;
  options.connect.application_name = "hilt sync";
  if (::isatty(STDERR_FILENO)) {
    options.progress = [](std::size_t done, std::size_t total) {
      std::cerr << "\rhilt sync: " << done << " of " << total << " runs" << std::flush;
    };
  }
  const fleet::SyncReport report = fleet::sync(store, target, options);
  if (options.progress) std::cerr << '\n';
  if (report.clock_offset_applied_s != 0) {
    std::cerr << "hilt sync: warning: this station's clock is " << report.clock_offset_s
              << " s off the server's; its runs are ordered on the server's time scale "
                 "(start_at = start_utc + offset)\n";
  }
  if (o.json) {
    std::cout << "{\"uploaded\":" << report.uploaded
              << ",\"already_there\":" << report.already_there << ",\"pending\":" << report.pending
              << ",\"refused\":" << report.refused.size()
              << ",\"clock_offset_s\":" << report.clock_offset_s << "}\n";
  } else {
    std::cout << "synced " << report.uploaded << " runs to " << report.target;
    if (report.already_there > 0)
      std::cout << " (" << report.already_there << " were already there: nothing changed)";
    std::cout << "; pending " << report.pending << '\n';
  }
  for (const std::string& why : report.refused) std::cerr << "hilt sync: refused: " << why << '\n';
  return report.refused.empty() ? terminal::kExitOk : terminal::kExitError;
}

Action setup(CLI::App& sub) {
  auto o = std::make_shared<SyncCommandOptions>();
  sub.add_option("--db", o->db, terminal::kDbOptionHelp);
  sub.add_option("--station", o->station, "station file whose fleet url names the server");
  sub.add_option("--fleet-url", o->fleet_url,
                 "central PostgreSQL, postgresql://USER@HOST:PORT/DB (default: $HILT_FLEET_URL, "
                 "else the station file's fleet url); password from ~/.pgpass or PGPASSWORD");
  sub.add_flag("--status", o->status,
               "show the outbox (pending runs, last success, last error) without connecting");
  sub.add_flag("--json", o->json, "JSON for scripts");
  sub.add_option("--connect-timeout", o->connect_timeout_s, "seconds to wait for the server")
      ->check(CLI::Range(1, 600));
  return [o]() {
    db::ResultsStore store = db::open_existing(terminal::resolve_database_path(o->db));
    return o->status ? show_status(store, o->json) : run_sync(store, *o);
  };
}

const RegisterCommand kRegister{
    {"sync", "upload finished runs to the fleet's central PostgreSQL, or show the outbox", setup}};

}  // namespace
}  // namespace hilt::cli
