#pragma once
// What a ResultsStore holds: its connection, the connection's prepared statements, what open()
// did, and who this process is. Internal to hilt::db: the results_store*.cpp files define
// ResultsStore's members by job (open, writes, queries, interrupted-run recovery) over this.
#include <filesystem>

#include "db/process_identity.hpp"
#include "db/results_store.hpp"
#include "db/sqlite.hpp"
#include "db/statement_cache.hpp"

namespace hilt::db {

struct ResultsStore::Impl {
  Impl(const std::filesystem::path& file, int flags) : db(file, flags) {}

  sqlite::Database db;        // declared before the statements: destroyed after them
  StatementCache cached{db};  // cached(sql): the prepared statement
  OpenReport report;
  ProcessIdentity self = current_process();
};

}  // namespace hilt::db
