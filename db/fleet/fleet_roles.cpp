#include "db/fleet/fleet_roles.hpp"

#include <algorithm>
#include <cctype>

#include "core/error.hpp"
#include "db/fleet/central_schema.hpp"

namespace hilt::fleet {
namespace {

void create_role_if_missing(pg::Connection& c, const std::string& role) {
  // Role names are checked identifiers, so quoting them in the statement is safe.
  c.exec("DO $$ BEGIN IF NOT EXISTS (SELECT 1 FROM pg_catalog.pg_roles WHERE rolname = '" + role +
             "') THEN CREATE ROLE \"" + role + "\" LOGIN; END IF; END $$",
         {}, "creating role " + role);
}

}  // namespace

void check_role_name(const std::string& name, const std::string& what) {
  const bool plain = !name.empty() && name.size() <= 63 &&
                     (std::islower(static_cast<unsigned char>(name[0])) || name[0] == '_') &&
                     std::all_of(name.begin(), name.end(), [](char ch) {
                       const auto c = static_cast<unsigned char>(ch);
                       return std::islower(c) || std::isdigit(c) || c == '_';
                     });
  if (!plain)
    throw InputError(what + " '" + name +
                     "': a role name is lower-case letters, digits and _ (at most 63), starting "
                     "with a letter or _");
}

void init_fleet_roles(pg::Connection& c, const FleetRoles& roles) {
  check_role_name(roles.station, "--station-role");
  check_role_name(roles.reader, "--reader-role");
  if (roles.station == roles.reader)
    throw InputError("--station-role and --reader-role must be two roles");
  ensure_central_schema(c, SchemaUse::write);
  pg::Transaction transaction(c);
  create_role_if_missing(c, roles.station);
  create_role_if_missing(c, roles.reader);
  const std::string st = "\"" + roles.station + "\"", rd = "\"" + roles.reader + "\"";
  // From nothing, so that a second init takes back whatever was granted by hand since.
  c.exec("REVOKE ALL ON SCHEMA hilt FROM PUBLIC, " + st + ", " + rd + ";" +
             "REVOKE ALL ON ALL TABLES IN SCHEMA hilt FROM PUBLIC, " + st + ", " + rd + ";" +
             "REVOKE ALL ON ALL SEQUENCES IN SCHEMA hilt FROM PUBLIC, " + st + ", " + rd,
         {}, "revoking the roles' privileges");
  c.exec("GRANT USAGE ON SCHEMA hilt TO " + st + ", " + rd + ";" +
             "GRANT SELECT ON ALL TABLES IN SCHEMA hilt TO " + rd + ";" +
             // Sync inserts with ON CONFLICT DO NOTHING and reads back what it sent.
             "GRANT SELECT, INSERT ON ALL TABLES IN SCHEMA hilt TO " + st + ";" +
             "GRANT USAGE ON ALL SEQUENCES IN SCHEMA hilt TO " + st + ";" +
             // The station's own row (its name, host, hilt version and clock offset) follows it.
             "GRANT UPDATE (name, host, hilt_version, clock_offset_s, last_sync_at) ON "
             "hilt.stations TO " +
             st,
         {}, "granting the roles' privileges");
  transaction.commit();
}

}  // namespace hilt::fleet
