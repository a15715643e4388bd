#pragma once
// A real PostgreSQL 15 server for tests and benchmarks (Debian's postgresql-15): initdb in a
// temporary directory, pg_ctl start on 127.0.0.1 and a free port, removed again at the end. When
// the process runs as root, initdb, pg_ctl and the server run as the `postgres` system user.
// Clients log in over TCP as role `hilt` with a password (scram-sha-256) that is in a PGPASSFILE
// of the server's; the superuser `postgres` is reached through the Unix socket in the directory.
#include <filesystem>
#include <string>

namespace hilt::testing {

class PostgresServer {
 public:
  struct Options {
    // Tests trade durability for speed (fsync off); benchmarks measure the server as shipped.
    bool durable = false;
  };

  // The PostgreSQL 15 binaries are installed (tests skip without them).
  static bool available();

  explicit PostgresServer(const Options& options);
  PostgresServer() : PostgresServer(Options{}) {}
  ~PostgresServer();
  PostgresServer(const PostgresServer&) = delete;
  PostgresServer& operator=(const PostgresServer&) = delete;

  // pg_ctl stop -m fast (sessions are terminated) and start again on the same port.
  void stop();
  void start();

  int port() const noexcept { return port_; }
  // postgresql://hilt@127.0.0.1:PORT/DATABASE (no password: it is in pgpass_file()).
  std::string url(const std::string& database) const;
  // The password of role hilt, and a PGPASSFILE that has it.
  static constexpr const char* kPassword = "Tr0ub4dor-hilt-test-secret";
  const std::filesystem::path& pgpass_file() const noexcept { return pgpass_; }

  // psql -At as superuser on `database`; returns its output (throws with stderr on failure).
  std::string psql(const std::string& sql, const std::string& database = "postgres") const;
  // A new empty database owned by role hilt.
  void create_database(const std::string& name) const;

 private:
  std::string run_as_owner(const std::string& command) const;  // shell command, output
  void init();

  Options options_;
  std::filesystem::path dir_;
  std::filesystem::path data_;
  std::filesystem::path pgpass_;
  int port_ = 0;
  bool running_ = false;
};

}  // namespace hilt::testing
