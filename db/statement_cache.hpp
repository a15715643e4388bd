#pragma once
// Prepared statements of one connection, by SQL text, and the lease that resets one after use.
// Internal to hilt::db (the results store's files share them).
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>

#include "db/sqlite.hpp"

namespace hilt::db {

// Prepared once per connection: the write path runs thousands of times per run.
class StatementCache {
 public:
  explicit StatementCache(sqlite::Database& db) : db_(db) {}

  // The statement for `sql`, prepared on its first use.
  sqlite::Statement& operator()(std::string_view sql);
  sqlite::Database& db() const noexcept { return db_; }

 private:
  sqlite::Database& db_;
  std::map<std::string, std::unique_ptr<sqlite::Statement>, std::less<>> statements_;
};

// Resets a cached statement when the caller is done with it, so that no read transaction stays
// open (which would hold back WAL checkpoints) and bindings do not leak into the next use.
class Lease {
 public:
  explicit Lease(sqlite::Statement& statement) : statement_(statement) {}
  Lease(const Lease&) = delete;
  Lease& operator=(const Lease&) = delete;
  ~Lease() { statement_.reset(); }
  sqlite::Statement* operator->() const noexcept { return &statement_; }
  sqlite::Statement& operator*() const noexcept { return statement_; }

 private:
  sqlite::Statement& statement_;
};

}  // namespace hilt::db
