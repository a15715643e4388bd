// `hilt db check`: ResultsStore's integrity check, read-only.
#include "db/results_store.hpp"
#include "db/schema.hpp"
#include "db/sqlite.hpp"

namespace hilt::db {

using sqlite::Database;
using sqlite::Statement;

CheckResult check_database(const std::filesystem::path& path) {
  CheckResult result;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    result.problems.push_back("no such file");
    return result;
  }
  try {
    // Read-only: a check never writes, migrates or recovers anything.
    Database db(path, SQLITE_OPEN_READONLY);
    db.set_busy_timeout(5000);
    result.version = read_user_version(db);
    {
      Statement q(db, "PRAGMA integrity_check");
      while (q.step()) {
        const std::string line = q.get_text(0);
        if (line != "ok") result.problems.push_back("integrity_check: " + line);
      }
    }
    {
      Statement q(db, "PRAGMA foreign_key_check");
      while (q.step()) {
        result.problems.push_back("foreign_key_check: table " + q.get_text(0) + " row " +
                                  std::to_string(q.get_int64(1)) + " refers to a missing row of " +
                                  q.get_text(2));
      }
    }
    if (result.version > schema_version()) {
      result.problems.push_back("schema version " + std::to_string(result.version) +
                                " is newer than this hilt knows (" +
                                std::to_string(schema_version()) + ")");
    }
  } catch (const DbError& e) {
    result.problems.push_back(e.what());
  }
  result.ok = result.problems.empty();
  return result;
}

}  // namespace hilt::db
