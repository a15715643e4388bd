#pragma once
// The schema history of the results database. Migration i takes PRAGMA user_version from i to i+1;
// they are applied in order, all in one transaction, after a backup of an existing file.
#include <filesystem>
#include <optional>
#include <span>
#include <string_view>

#include "db/sqlite.hpp"

namespace hilt::db {

// kMigrations[i] is the SQL that turns version i into version i+1 (version 0: an empty file).
std::span<const std::string_view> migrations() noexcept;

int read_user_version(sqlite::Database& db);

struct MigrationResult {
  int from = 0;
  int to = 0;
  std::optional<std::filesystem::path> backup;
};

// Brings the database to schema_version(): refuses a newer version (DbError naming the file and
// both versions), backs up an existing older one with VACUUM INTO "<file>.v<N>.bak" and applies the
// missing migrations in one IMMEDIATE transaction. allow_migration = false turns an older version
// into an error instead. A new (version 0) file is created without a backup.
MigrationResult migrate(sqlite::Database& db, bool allow_migration);

// Applies migrations up to `target` only (tests build old-version files with it).
void migrate_to(sqlite::Database& db, int target);

}  // namespace hilt::db
