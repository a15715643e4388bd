#pragma once
// The results database's errors; every message names the database file.
#include "core/error.hpp"

namespace hilt::db {

// Any database failure: unreadable, corrupt, newer schema, constraint violated, unknown run.
class DbError : public hilt::Error {
 public:
  using hilt::Error::Error;
};

// A run id that is not in the database (`hilt show 999`).
class RunNotFound : public DbError {
 public:
  using DbError::DbError;
};

}  // namespace hilt::db
