#pragma once
// Small RAII layer over libpq (internal to hilt::fleet, as db/sqlite.hpp is over SQLite): a
// move-only Connection owning the PGconn*, a Result owning the PGresult*, text parameters bound
// with PQexecParams. Every failure is a FleetError naming the server (without its password).
// libpq's header stays in the .cpp files of db/fleet (design rule): its handles are declared here.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "db/fleet/fleet_error.hpp"
#include "db/fleet/fleet_target.hpp"

// libpq's PGconn and PGresult.
extern "C" {
struct pg_conn;
struct pg_result;
}

namespace hilt::fleet::pg {

struct ConnectionDeleter {
  void operator()(pg_conn* connection) const noexcept;
};
struct ResultDeleter {
  void operator()(pg_result* result) const noexcept;
};

// Text parameters ($1, $2, ...); nullopt is SQL NULL.
using Params = std::vector<std::optional<std::string>>;

class Result {
 public:
  explicit Result(pg_result* result) : result_(result) {}
  int rows() const noexcept;
  bool is_null(int row, int column) const noexcept;
  // NULL reads as "".
  std::string_view text(int row, int column) const noexcept;
  std::string get_text(int row, int column) const { return std::string(text(row, column)); }
  std::int64_t get_int64(int row, int column) const;
  double get_double(int row, int column) const;  // NULL reads as NaN
  std::optional<double> get_optional_double(int row, int column) const;

 private:
  std::unique_ptr<pg_result, ResultDeleter> result_;
};

struct ConnectOptions {
  int connect_timeout_s = 10;             // libpq connect_timeout (per host address)
  int lock_timeout_s = 60;                // a statement waiting longer for a lock fails
  std::string application_name = "hilt";  // seen in pg_stat_activity
};

class Connection {
 public:
  // Connects (blocking, at most connect_timeout_s per address); throws FleetError
  // "fleet server DISPLAY (SOURCE): cannot connect: <libpq's reason>".
  Connection(const FleetTarget& target, const ConnectOptions& options = {});

  // Runs one statement (without params: one or more); throws FleetError
  // "fleet server DISPLAY: WHAT: <server message>".
  Result exec(const std::string& sql, const Params& params = {}, std::string_view what = {});
  // The server's time now (clock_timestamp()), as Unix seconds.
  double server_time_s();

  const std::string& display() const noexcept { return display_; }
  const FleetTarget& target() const noexcept { return target_; }
  pg_conn* handle() const noexcept { return connection_.get(); }

 private:
  [[noreturn]] void fail(std::string_view what, const pg_result* result) const;

  FleetTarget target_;
  std::string display_;
  std::unique_ptr<pg_conn, ConnectionDeleter> connection_;
};

// BEGIN on construction; ROLLBACK in the (non-throwing) destructor unless commit() ran.
class Transaction {
 public:
  explicit Transaction(Connection& connection);
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  ~Transaction();
  void commit();

 private:
  Connection& connection_;
  bool done_ = false;
};

}  // namespace hilt::fleet::pg
