#include "tests/support/postgres_server.hpp"

#include <netinet/in.h>
#include <pwd.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace hilt::testing {
namespace {

const std::filesystem::path kBin = "/usr/lib/postgresql/15/bin";

std::string quote(const std::string& text) {
  std::string out = "'";
  for (const char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// A port nobody listens on now (the kernel's choice for port 0).
int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof address;
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
    if (fd >= 0) ::close(fd);
    throw std::runtime_error("no free port on 127.0.0.1");
  }
  ::close(fd);
  return ntohs(address.sin_port);
}

// Runs a shell command; returns its stdout and stderr, throws with them on a non-zero exit.
std::string shell(const std::string& command) {
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) throw std::runtime_error("popen failed: " + command);
  std::string output;
  std::array<char, 4096> buffer{};
  while (std::size_t n = std::fread(buffer.data(), 1, buffer.size(), pipe))
    output.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("failed: " + command + "\n" + output);
  return output;
}

bool is_root() { return ::geteuid() == 0; }

}  // namespace

bool PostgresServer::available() {
  return std::filesystem::exists(kBin / "initdb") && std::filesystem::exists(kBin / "pg_ctl") &&
         std::filesystem::exists(kBin / "psql") && (!is_root() || ::getpwnam("postgres"));
}

std::string PostgresServer::run_as_owner(const std::string& command) const {
  return shell(is_root() ? "runuser -u postgres -- " + command : command);
}

PostgresServer::PostgresServer(const Options& options) : options_(options) {
  std::string pattern = (std::filesystem::temp_directory_path() / "hilt-pg-XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  dir_ = pattern;
  data_ = dir_ / "data";
  pgpass_ = dir_ / "pgpass";
  try {
    init();
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
    throw;
  }
}

void PostgresServer::init() {
  if (is_root()) {
    const passwd* owner = ::getpwnam("postgres");
    if (owner == nullptr || ::chown(dir_.c_str(), owner->pw_uid, owner->pw_gid) != 0)
      throw std::runtime_error("cannot give " + dir_.string() + " to the postgres user");
  }
  run_as_owner((kBin / "initdb").string() + " --no-sync -U postgres -E UTF8 --locale=C.UTF-8" +
               " --auth-local=trust --auth-host=scram-sha-256 -D " + quote(data_.string()));
  std::ofstream conf(data_ / "postgresql.conf", std::ios::app);
  conf << "listen_addresses = '127.0.0.1'\n"
       << "unix_socket_directories = '" << dir_.string() << "'\n"
       << "max_connections = 40\n";
  if (!options_.durable) conf << "fsync = off\nsynchronous_commit = off\nfull_page_writes = off\n";
  conf.close();
  for (int attempt = 0;; ++attempt) {
    port_ = free_port();
    try {
      start();
      break;
    } catch (const std::exception&) {
      if (attempt == 4) throw;  // another process took the port between the check and the start
    }
  }
  psql(std::string("CREATE ROLE hilt LOGIN CREATEDB PASSWORD '") + kPassword + "'");
  std::ofstream(pgpass_) << "127.0.0.1:" << port_ << ":*:hilt:" << kPassword << '\n';
  std::filesystem::permissions(
      pgpass_, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
}

PostgresServer::~PostgresServer() {
  try {
    if (running_)
      run_as_owner((kBin / "pg_ctl").string() + " stop -m immediate -w -D " +
                   quote(data_.string()));
  } catch (...) {
    // Never throw from a destructor; the directory goes either way.
  }
  std::error_code ec;
  std::filesystem::remove_all(dir_, ec);
}

void PostgresServer::start() {
  run_as_owner((kBin / "pg_ctl").string() + " start -w -t 60 -D " + quote(data_.string()) + " -l " +
               quote((dir_ / "server.log").string()) + " -o " +
               quote("-p " + std::to_string(port_)));
  running_ = true;
}

void PostgresServer::stop() {
  run_as_owner((kBin / "pg_ctl").string() + " stop -m fast -w -D " + quote(data_.string()));
  running_ = false;
}

std::string PostgresServer::url(const std::string& database) const {
  return "postgresql://hilt@127.0.0.1:" + std::to_string(port_) + "/" + database;
}

std::string PostgresServer::psql(const std::string& sql, const std::string& database) const {
  std::string out = shell((kBin / "psql").string() + " -X -q -At -v ON_ERROR_STOP=1 -h " +
                          quote(dir_.string()) + " -p " + std::to_string(port_) +
                          " -U postgres -d " + quote(database) + " -c " + quote(sql));
  while (!out.empty() && out.back() == '\n') out.pop_back();
  return out;
}

void PostgresServer::create_database(const std::string& name) const {
  psql("CREATE DATABASE " + name + " OWNER hilt STRATEGY FILE_COPY");
}

}  // namespace hilt::testing
