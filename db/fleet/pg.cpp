#include "db/fleet/pg.hpp"

#include <libpq-fe.h>

#include <charconv>
#include <cmath>
#include <limits>

namespace hilt::fleet::pg {
namespace {

// libpq's messages end with a newline and may span lines ("...failed: Connection refused\n\tIs
// the server running..."): one line for a log.
std::string one_line(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  for (std::size_t at = text.find_first_of("\n\t"); at != std::string::npos;
       at = text.find_first_of("\n\t", at)) {
    std::size_t end = text.find_first_not_of("\n\t ", at);
    if (end == std::string::npos) end = text.size();
    text.replace(at, end - at, "; ");
    at += 2;
  }
  return text;
}

// SQLSTATE classes that mean the link or the server went away, not that a statement was refused:
// 08 connection exception, 57P01..57P05 shutdown / crash / cannot connect now.
bool is_connection_state(std::string_view state) {
  return state.starts_with("08") || state.starts_with("57P");
}

}  // namespace

void ConnectionDeleter::operator()(pg_conn* connection) const noexcept { PQfinish(connection); }
void ResultDeleter::operator()(pg_result* result) const noexcept { PQclear(result); }

int Result::rows() const noexcept { return PQntuples(result_.get()); }
bool Result::is_null(int row, int column) const noexcept {
  return PQgetisnull(result_.get(), row, column) != 0;
}
std::string_view Result::text(int row, int column) const noexcept {
  return {PQgetvalue(result_.get(), row, column),
          static_cast<std::size_t>(PQgetlength(result_.get(), row, column))};
}

std::int64_t Result::get_int64(int row, int column) const {
  const std::string_view t = text(row, column);
  std::int64_t value = 0;
  std::from_chars(t.data(), t.data() + t.size(), value);
  return value;
}

double Result::get_double(int row, int column) const {
  if (is_null(row, column)) return std::numeric_limits<double>::quiet_NaN();
  const std::string_view t = text(row, column);
  double value = 0;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
  if (ec != std::errc()) {
    if (t == "NaN") return std::numeric_limits<double>::quiet_NaN();
    if (t == "Infinity") return std::numeric_limits<double>::infinity();
    if (t == "-Infinity") return -std::numeric_limits<double>::infinity();
  }
  return value;
}

std::optional<double> Result::get_optional_double(int row, int column) const {
  if (is_null(row, column)) return std::nullopt;
  return get_double(row, column);
}

Connection::Connection(const FleetTarget& target, const ConnectOptions& options)
    : target_(target), display_(target.display() + " (" + target.source + ")") {
  const std::string timeout = std::to_string(options.connect_timeout_s);
  const std::string server_options =
      "-c lock_timeout=" + std::to_string(options.lock_timeout_s * 1000);
  // Defaults first: what the URL itself says wins (expand_dbname processes it in place).
  const char* keywords[] = {"connect_timeout",
                            "keepalives",
                            "keepalives_idle",
                            "keepalives_interval",
                            "keepalives_count",
                            "tcp_user_timeout",
                            "client_encoding",
                            "options",
                            "fallback_application_name",
                            "dbname",
                            nullptr};
  const char* values[] = {timeout.c_str(),
                          "1",
                          "10",
                          "5",
                          "3",
                          "60000",  // ms unacknowledged on a dead link: a sync never hangs
                          "UTF8",
                          server_options.c_str(),
                          options.application_name.c_str(),
                          target.url.c_str(),
                          nullptr};
  connection_.reset(PQconnectdbParams(keywords, values, 1));
  if (!connection_) throw FleetError("fleet server " + display_ + ": out of memory", "", true);
  if (PQstatus(connection_.get()) != CONNECTION_OK) {
    throw FleetError("fleet server " + display_ + ": cannot connect: " +
                         without_password(one_line(PQerrorMessage(connection_.get())), target_),
                     "", true);
  }
}

void Connection::fail(std::string_view what, const pg_result* result) const {
  const char* state = result != nullptr ? PQresultErrorField(result, PG_DIAG_SQLSTATE) : nullptr;
  const std::string sqlstate = state != nullptr ? state : "";
  const bool lost = PQstatus(connection_.get()) == CONNECTION_BAD || is_connection_state(sqlstate);
  std::string message = result != nullptr ? PQresultErrorMessage(result) : "";
  if (message.empty()) message = PQerrorMessage(connection_.get());
  message = without_password(one_line(message), target_);
  std::string text = "fleet server " + display_ + ": ";
  if (!what.empty()) text += std::string(what) + ": ";
  if (lost) text += "connection lost: ";
  text += message;
  if (!sqlstate.empty() && !lost) text += " (SQLSTATE " + sqlstate + ")";
  throw FleetError(text, sqlstate, lost);
}

Result Connection::exec(const std::string& sql, const Params& params, std::string_view what) {
  std::vector<const char*> values;
  values.reserve(params.size());
  for (const auto& p : params) values.push_back(p ? p->c_str() : nullptr);
  // Without parameters, PQexec: it takes several statements (a migration) in one string.
  PGresult* raw =
      params.empty() ? PQexec(connection_.get(), sql.c_str())
                     : PQexecParams(connection_.get(), sql.c_str(), static_cast<int>(values.size()),
                                    nullptr, values.data(), nullptr, nullptr, 0);
  Result result(raw);
  const ExecStatusType status = raw != nullptr ? PQresultStatus(raw) : PGRES_FATAL_ERROR;
  if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) fail(what, raw);
  return result;
}

double Connection::server_time_s() {
  return exec("SELECT extract(epoch FROM clock_timestamp())::float8", {}, "reading its clock")
      .get_double(0, 0);
}

Transaction::Transaction(Connection& connection) : connection_(connection) {
  connection_.exec("BEGIN");
}

Transaction::~Transaction() {
  if (done_) return;
  try {
    // After a lost connection there is nothing to roll back: the server already did.
    if (PQstatus(connection_.handle()) == CONNECTION_OK) connection_.exec("ROLLBACK");
  } catch (...) {
    // Never throw from a destructor; the server rolls back an aborted transaction itself.
  }
}

void Transaction::commit() {
  connection_.exec("COMMIT", {}, "commit");
  done_ = true;
}

}  // namespace hilt::fleet::pg
