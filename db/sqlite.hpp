#pragma once
// Small RAII layer over the SQLite C API (in the spirit of SQLiteCpp): a move-only Database owning
// the sqlite3*, a Statement owning the sqlite3_stmt* with typed bind/get, and a Transaction that
// rolls back in its non-throwing destructor unless committed. Internal to hilt::db.
#include <sqlite3.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "db/db_error.hpp"

namespace hilt::db::sqlite {

struct DatabaseDeleter {
  void operator()(sqlite3* db) const noexcept { sqlite3_close_v2(db); }
};
struct StatementDeleter {
  void operator()(sqlite3_stmt* stmt) const noexcept { sqlite3_finalize(stmt); }
};

class Database {
 public:
  // flags: SQLITE_OPEN_READWRITE [| SQLITE_OPEN_CREATE] or SQLITE_OPEN_READONLY.
  Database(const std::filesystem::path& path, int flags);

  sqlite3* handle() const noexcept { return db_.get(); }
  const std::filesystem::path& path() const noexcept { return path_; }

  // Runs SQL without parameters (schema, pragmas, BEGIN/COMMIT); throws DbError naming the file.
  void exec(std::string_view sql);
  void set_busy_timeout(int ms);
  std::int64_t last_insert_rowid() const noexcept;
  int changes() const noexcept;

  // Throws DbError "database FILE: what: sqlite message (code)" for a non-OK result code.
  [[noreturn]] void fail(std::string_view what, int code) const;

 private:
  std::filesystem::path path_;
  std::unique_ptr<sqlite3, DatabaseDeleter> db_;
};

class Statement {
 public:
  Statement(Database& db, std::string_view sql);

  // Parameters are 1-based, as in SQLite. Strings are bound with their length (NULs kept).
  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, int value) { return bind(index, static_cast<std::int64_t>(value)); }
  Statement& bind(int index, double value);  // NaN is stored as NULL by SQLite
  Statement& bind(int index, std::string_view value);
  Statement& bind(int index, const std::string& value) {
    return bind(index, std::string_view(value));
  }
  Statement& bind(int index, const char* value) { return bind(index, std::string_view(value)); }
  Statement& bind_null(int index);
  // Index of a named parameter (":name"); throws DbError when the SQL has no such parameter.
  int parameter_index(const char* name) const;
  template <typename T>
  Statement& bind(int index, const std::optional<T>& value) {
    return value ? bind(index, *value) : bind_null(index);
  }

  // Steps once: true when a row is available, false when done. Throws on error.
  bool step();
  // Steps to completion of a statement that returns no rows.
  void run();
  void reset() noexcept;

  // Columns are 0-based, as in SQLite.
  int column_count() const noexcept { return sqlite3_column_count(stmt_.get()); }
  bool is_null(int column) const noexcept;
  std::int64_t get_int64(int column) const noexcept;
  int get_int(int column) const noexcept { return static_cast<int>(get_int64(column)); }
  double get_double(int column) const noexcept;  // NULL reads as NaN
  std::optional<double> get_optional_double(int column) const noexcept;
  std::string get_text(int column) const;  // NULL reads as ""
  // Into an existing string, reusing its capacity (the hot path of long listings).
  void get_text(int column, std::string& out) const;

 private:
  Database* db_;
  std::string sql_;
  std::unique_ptr<sqlite3_stmt, StatementDeleter> stmt_;
};

// BEGIN IMMEDIATE (take the write lock up front, so a busy timeout applies before any work is done
// rather than a deadlock on upgrade); rolls back in the destructor unless commit() was called.
class Transaction {
 public:
  explicit Transaction(Database& db);
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  ~Transaction();
  void commit();

 private:
  Database& db_;
  bool done_ = false;
};

}  // namespace hilt::db::sqlite
