// hilt fleet init --url URL [--station-role NAME] [--reader-role NAME]: the central schema and
// its two least-privilege roles, run once by the server's owner (docs/fleet.md, "Roles").
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "db/fleet/central_schema.hpp"
#include "db/fleet/fleet_roles.hpp"
#include "db/fleet/fleet_target.hpp"
#include "db/fleet/pg.hpp"
#include "harness/cli/command.hpp"
#include "harness/cli/terminal/defaults.hpp"

namespace hilt::cli {
namespace {

struct FleetInitOptions {
  std::optional<std::string> url;
  fleet::FleetRoles roles;
  int connect_timeout_s = 10;
};

int init(const FleetInitOptions& o) {
  const fleet::FleetTarget target = terminal::require_fleet_target(o.url);
  fleet::pg::ConnectOptions connect;
  connect.connect_timeout_s = o.connect_timeout_s;
  connect.application_name = "hilt fleet init";
  fleet::pg::Connection connection(target, connect);
  fleet::init_fleet_roles(connection, o.roles);
  std::cout << "central schema version " << fleet::central_schema_version() << " on "
            << connection.display() << "\n"
            << "  role " << o.roles.station
            << ": stations (insert runs; no UPDATE of a run, no DELETE, no DDL)\n"
            << "  role " << o.roles.reader << ": hilt history --fleet, hilt trend (read only)\n"
            << "give each a password (ALTER ROLE " << o.roles.station
            << " PASSWORD '...'), or make per-station login roles members of it; stations then "
               "use postgresql://"
            << o.roles.station << "@HOST:PORT/DB\n";
  return terminal::kExitOk;
}

Action setup(CLI::App& sub) {
  auto o = std::make_shared<FleetInitOptions>();
  sub.require_subcommand(1);
  CLI::App* init_cmd = sub.add_subcommand(
      "init", "create (or upgrade) the central schema and the station and reader roles");
  init_cmd->add_option("--url", o->url,
                       "the server as its owner, postgresql://OWNER@HOST:PORT/DB (a role that may "
                       "create roles; default $HILT_FLEET_URL)");
  init_cmd->add_option("--station-role", o->roles.station,
                       "the stations' role (default hilt_station)");
  init_cmd->add_option("--reader-role", o->roles.reader, "the readers' role (default hilt_reader)");
  init_cmd->add_option("--connect-timeout", o->connect_timeout_s, "seconds to wait for the server")
      ->check(CLI::Range(1, 600));
  return [o] { return init(*o); };
}

const RegisterCommand kRegister{
    {"fleet", "set up the fleet's central PostgreSQL (schema and least-privilege roles)", setup}};

}  // namespace
}  // namespace hilt::cli
