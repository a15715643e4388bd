// hilt history [--fleet]: one line per run, newest first, from the results database or the
// fleet's central server.
#include <spdlog/spdlog.h>

#include <iostream>
#include <memory>

#include "core/error.hpp"
#include "db/fleet/central_schema.hpp"
#include "db/results_store.hpp"
#include "harness/cli/command.hpp"
#include "harness/cli/terminal/defaults.hpp"
#include "harness/report/fleet_formats.hpp"
#include "harness/report/record_formats.hpp"

namespace hilt::cli {
namespace {

struct HistoryOptions {
  std::optional<std::string> db;  // unset: $HILT_DB, then ./hilt.db
  std::optional<std::string> unit;
  std::optional<std::string> status;
  std::optional<std::string> since;
  std::size_t limit = 0;
  bool marginal = false;
  bool json = false;
  bool fleet = false;
  std::optional<std::string> fleet_url;
  std::optional<std::string> station;
  std::optional<std::string> batch;
};

int fleet_history(const HistoryOptions& o) {
  if (o.batch)
    throw InputError(
        "--batch with --fleet: the central server does not list batches yet; "
        "give --batch without --fleet (this station's database)");
  fleet::FleetHistoryFilter filter;
  filter.station = o.station;
  filter.unit_serial = o.unit;
  if (o.status) filter.status = hilt::parse_run_status(*o.status);
  if (o.since) filter.since_utc = db::normalize_utc(*o.since);
  filter.marginal_only = o.marginal;
  filter.batch_uuid = o.batch;
  filter.limit = o.limit;
  fleet::pg::Connection connection(terminal::require_fleet_target(o.fleet_url));
  fleet::ensure_central_schema(connection, fleet::SchemaUse::read);
  report::write_fleet_history(std::cout, o.json, fleet::fleet_history(connection, filter));
  return terminal::kExitOk;
}

Action setup(CLI::App& sub) {
  auto options = std::make_shared<HistoryOptions>();
  sub.add_option("--db", options->db, terminal::kDbOptionHelp);
  sub.add_option("--unit", options->unit, "only runs of this unit serial number");
  sub.add_option("--status", options->status,
                 "only runs with this status: running, passed, failed, aborted, error, "
                 "interrupted");
  sub.add_option("--since", options->since, "only runs started at or after this UTC date/time");
  sub.add_option("--limit", options->limit, "at most N runs (0: all)");
  sub.add_flag("--marginal", options->marginal,
               "only passed runs with a marginal measurement (inside its limits, outside its "
               "marginal band)");
  sub.add_option("--batch", options->batch,
                 "only the runs of this batch (its UUID, or the start of it as history shows it)");
  sub.add_flag("--json", options->json, "JSON array for scripts");
  CLI::Option* fleet = sub.add_flag(
      "--fleet", options->fleet,
      "every station's runs from the central server (newest first on the server's time scale)");
  sub.add_option("--fleet-url", options->fleet_url, "the central server (default $HILT_FLEET_URL)")
      ->needs(fleet);
  sub.add_option("--station", options->station, "only runs of this station (name or UUID)")
      ->needs(fleet);
  return [options]() {
    if (options->batch && options->batch->size() < 8)
      throw InputError("--batch " + *options->batch +
                       ": give the batch's UUID or at least its first 8 characters");
    if (options->fleet) return fleet_history(*options);
    db::HistoryFilter filter;
    filter.unit_serial = options->unit;
    if (options->status) filter.status = parse_run_status(*options->status);
    if (options->since) filter.since_utc = db::normalize_utc(*options->since);
    filter.marginal_only = options->marginal;
    filter.limit = options->limit;
    filter.batch_uuid = options->batch;
    db::ResultsStore store = db::open_existing(terminal::resolve_database_path(options->db));
    for (const std::string& line : report::describe_open(store)) spdlog::warn("{}", line);
    report::write_history(std::cout, options->json, store, filter);
    return terminal::kExitOk;
  };
}

const RegisterCommand kRegister{{"history", "list runs, newest first", setup}};

}  // namespace
}  // namespace hilt::cli
