#pragma once
// `hilt fleet init`: the central schema and its two roles with least privilege (docs/fleet.md,
// "Roles"). The station role may insert runs and read what sync reads back (no UPDATE of a run, no
// DELETE, no TRUNCATE, no DDL); the reader role may only read. Run by the server's owner (a role
// that may create roles); idempotent, so it is also how a new hilt's migration and grants reach
// the server (stations, without DDL, cannot migrate it).
#include <string>

#include "db/fleet/pg.hpp"

namespace hilt::fleet {

struct FleetRoles {
  std::string station = "hilt_station";
  std::string reader = "hilt_reader";
};

// Throws InputError when a name is not a plain lower-case SQL identifier.
void check_role_name(const std::string& name, const std::string& what);

// Creates or upgrades the central schema, creates the roles (LOGIN, no password: give each one
// with ALTER ROLE ... PASSWORD, or make login roles members of them) when missing, and (re)grants
// exactly their privileges. One transaction.
void init_fleet_roles(pg::Connection& connection, const FleetRoles& roles);

}  // namespace hilt::fleet
