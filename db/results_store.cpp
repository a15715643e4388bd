// ResultsStore's life: open (create, migrate, recover), move, the database path.
#include "db/results_store.hpp"

#include <cstdlib>

#include "db/results_store_impl.hpp"
#include "db/schema.hpp"

namespace hilt::db {

using sqlite::Database;

namespace {

// Set on every connection: WAL (readers never block the writer), foreign keys, checkpoint and
// journal sizes, and the durability asked for.
void configure_connection(Database& db, Durability durability) {
  db.exec("PRAGMA journal_mode = WAL");
  db.exec("PRAGMA foreign_keys = ON");
  db.exec("PRAGMA wal_autocheckpoint = 8192");
  db.exec("PRAGMA journal_size_limit = 67108864");
  db.exec(durability == Durability::full ? "PRAGMA synchronous = FULL"
                                         : "PRAGMA synchronous = NORMAL");
}

}  // namespace

ResultsStore::ResultsStore(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ResultsStore::ResultsStore(ResultsStore&&) noexcept = default;
ResultsStore& ResultsStore::operator=(ResultsStore&&) noexcept = default;
ResultsStore::~ResultsStore() = default;

ResultsStore ResultsStore::open(const std::filesystem::path& path, const OpenOptions& options) {
  std::error_code ec;
  const bool exists = std::filesystem::exists(path, ec);
  if (!exists && !options.create_if_missing) {
    throw DbError("database " + path.string() +
                  ": no such file (a run creates it; choose another with --db or HILT_DB)");
  }
  if (exists && !std::filesystem::is_regular_file(path, ec)) {
    throw DbError("database " + path.string() + ": not a regular file");
  }
  int flags = SQLITE_OPEN_READWRITE;
  if (options.create_if_missing) flags |= SQLITE_OPEN_CREATE;
  auto impl = std::make_unique<Impl>(path, flags);
  Database& db = impl->db;
  db.set_busy_timeout(options.busy_timeout_ms);

  // Read before anything writes: a file that is not a database fails here, untouched.
  const int version = read_user_version(db);
  if (version > schema_version() ||
      (version > 0 && version < schema_version() && !options.migrate)) {
    migrate(db, options.migrate);  // throws "newer" or "older, run hilt db migrate"
  }
  configure_connection(db, options.durability);
  const MigrationResult migration = migrate(db, options.migrate);
  impl->report.version_found = migration.from;
  impl->report.version_now = migration.to;
  impl->report.backup = migration.backup;

  ResultsStore store(std::move(impl));
  if (options.recover_interrupted) {
    store.impl_->report.interrupted_runs = store.recover_interrupted_runs();
  }
  return store;
}

const std::filesystem::path& ResultsStore::path() const noexcept { return impl_->db.path(); }
const OpenReport& ResultsStore::open_report() const noexcept { return impl_->report; }

ResultsStore open_existing(const std::filesystem::path& path) {
  OpenOptions options;
  options.create_if_missing = false;
  return ResultsStore::open(path, options);
}

}  // namespace hilt::db
