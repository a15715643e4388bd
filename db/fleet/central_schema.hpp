#pragma once
// The central schema (PostgreSQL, schema `hilt`), versioned with its own migrations: migration i
// takes the version from i to i+1 and is recorded in hilt.schema_version. Documented for SQL users
// in docs/fleet.md. A released migration is never edited.
#include <span>
#include <string_view>

#include "db/fleet/pg.hpp"

namespace hilt::fleet {

// The central schema version this hilt writes and reads.
int central_schema_version() noexcept;
std::span<const std::string_view> central_migrations() noexcept;

// The version on the server: 0 when no station has created the schema yet.
int read_central_version(pg::Connection& connection);

enum class SchemaUse { read, write };

// For write (sync): creates or upgrades an older schema in one transaction, under an advisory
// lock so that two stations syncing at once do it once. For read (history, trend): an older or
// missing schema is an error. Either way a newer schema is a FleetError naming both versions,
// and nothing is changed on the server.
void ensure_central_schema(pg::Connection& connection, SchemaUse use);

// Applies the migrations up to `target` only (tests build older servers with it).
void migrate_central_to(pg::Connection& connection, int target);

}  // namespace hilt::fleet
