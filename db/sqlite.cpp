#include "db/sqlite.hpp"

#include <cmath>
#include <limits>

namespace hilt::db::sqlite {

namespace {
// Memory statistics take a global mutex on every allocation; hilt does not read them. This must run
// before SQLite initialises; SQLite is used only by this library, so the first open is early
// enough.
void configure_sqlite_once() noexcept {
  static const bool configured = [] {
    sqlite3_config(SQLITE_CONFIG_MEMSTATUS, 0);  // SQLITE_MISUSE if already initialised: harmless
    return true;
  }();
  (void)configured;
}
}  // namespace

Database::Database(const std::filesystem::path& path, int flags) : path_(path) {
  configure_sqlite_once();
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &raw, flags | SQLITE_OPEN_NOMUTEX, nullptr);
  db_.reset(raw);  // closed by the deleter even when open failed
  if (rc != SQLITE_OK) {
    const std::string message = raw ? sqlite3_errmsg(raw) : sqlite3_errstr(rc);
    throw DbError("database " + path.string() + ": cannot open: " + message + " (" +
                  sqlite3_errstr(rc) + ")");
  }
  sqlite3_extended_result_codes(raw, 1);
}

void Database::fail(std::string_view what, int code) const {
  const int primary = code & 0xff;
  const std::string file = "database " + path_.string() + ": ";
  if (primary == SQLITE_NOTADB) {
    throw DbError(file + "not an SQLite database, or its header is damaged (" +
                  sqlite3_errstr(code) + "); the file was left unchanged");
  }
  const std::string detail = sqlite3_errmsg(db_.get());
  const std::string kind = sqlite3_errstr(code);
  std::string message = file + std::string(what) + ": " + detail;
  if (detail != kind) message += " (" + kind + ")";
  if (primary == SQLITE_CORRUPT) {
    message += "; the file was left unchanged, see `hilt db check`";
  }
  throw DbError(message);
}

void Database::exec(std::string_view sql) {
  const std::string text(sql);
  const int rc = sqlite3_exec(db_.get(), text.c_str(), nullptr, nullptr, nullptr);
  if (rc != SQLITE_OK) fail(text.substr(0, 60), rc);
}

void Database::set_busy_timeout(int ms) {
  const int rc = sqlite3_busy_timeout(db_.get(), ms);
  if (rc != SQLITE_OK) fail("busy timeout", rc);
}

std::int64_t Database::last_insert_rowid() const noexcept {
  return sqlite3_last_insert_rowid(db_.get());
}

int Database::changes() const noexcept { return sqlite3_changes(db_.get()); }

Statement::Statement(Database& db, std::string_view sql) : db_(&db), sql_(sql) {
  sqlite3_stmt* raw = nullptr;
  const int rc =
      sqlite3_prepare_v2(db.handle(), sql_.data(), static_cast<int>(sql_.size()), &raw, nullptr);
  stmt_.reset(raw);
  if (rc != SQLITE_OK) db.fail("prepare `" + sql_.substr(0, 60) + "`", rc);
}

Statement& Statement::bind(int index, std::int64_t value) {
  const int rc = sqlite3_bind_int64(stmt_.get(), index, value);
  if (rc != SQLITE_OK) db_->fail("bind", rc);
  return *this;
}

Statement& Statement::bind(int index, double value) {
  const int rc = sqlite3_bind_double(stmt_.get(), index, value);
  if (rc != SQLITE_OK) db_->fail("bind", rc);
  return *this;
}

Statement& Statement::bind(int index, std::string_view value) {
  const int rc = sqlite3_bind_text64(stmt_.get(), index, value.data(), value.size(),
                                     SQLITE_TRANSIENT, SQLITE_UTF8);
  if (rc != SQLITE_OK) db_->fail("bind", rc);
  return *this;
}

Statement& Statement::bind_null(int index) {
  const int rc = sqlite3_bind_null(stmt_.get(), index);
  if (rc != SQLITE_OK) db_->fail("bind", rc);
  return *this;
}

int Statement::parameter_index(const char* name) const {
  const int index = sqlite3_bind_parameter_index(stmt_.get(), name);
  if (index == 0) db_->fail(std::string("no parameter ") + name, SQLITE_RANGE);
  return index;
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_.get());
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  db_->fail("`" + sql_.substr(0, 60) + "`", rc);
}

void Statement::run() {
  while (step()) {
  }
}

void Statement::reset() noexcept {
  sqlite3_reset(stmt_.get());
  sqlite3_clear_bindings(stmt_.get());
}

bool Statement::is_null(int column) const noexcept {
  return sqlite3_column_type(stmt_.get(), column) == SQLITE_NULL;
}

std::int64_t Statement::get_int64(int column) const noexcept {
  return sqlite3_column_int64(stmt_.get(), column);
}

double Statement::get_double(int column) const noexcept {
  if (is_null(column)) return std::numeric_limits<double>::quiet_NaN();
  return sqlite3_column_double(stmt_.get(), column);
}

std::optional<double> Statement::get_optional_double(int column) const noexcept {
  if (is_null(column)) return std::nullopt;
  return sqlite3_column_double(stmt_.get(), column);
}

std::string Statement::get_text(int column) const {
  const auto* text = sqlite3_column_text(stmt_.get(), column);
  if (text == nullptr) return {};
  const int bytes = sqlite3_column_bytes(stmt_.get(), column);
  return std::string(reinterpret_cast<const char*>(text), static_cast<std::size_t>(bytes));
}

Transaction::Transaction(Database& db) : db_(db) { db_.exec("BEGIN IMMEDIATE"); }

Transaction::~Transaction() {
  if (done_) return;
  // Never throw from a destructor: a failed rollback leaves SQLite to roll back at close.
  sqlite3_exec(db_.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
}

void Transaction::commit() {
  db_.exec("COMMIT");
  done_ = true;
}

void Statement::get_text(int column, std::string& out) const {
  const auto* text = sqlite3_column_text(stmt_.get(), column);
  if (text == nullptr) {
    out.clear();
    return;
  }
  out.assign(reinterpret_cast<const char*>(text),
             static_cast<std::size_t>(sqlite3_column_bytes(stmt_.get(), column)));
}

}  // namespace hilt::db::sqlite
