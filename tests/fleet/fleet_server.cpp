#include "tests/fleet/fleet_server.hpp"

#include <stdlib.h>

#include <atomic>
#include <cctype>
#include <memory>

namespace hilt::fleet::testing {
namespace {

std::unique_ptr<hilt::testing::PostgresServer> the_server;

class PostgresEnvironment : public ::testing::Environment {
 public:
  void SetUp() override {
    if (!hilt::testing::PostgresServer::available()) return;
    the_server = std::make_unique<hilt::testing::PostgresServer>();
    // libpq finds role hilt's password here, as a station finds it in ~/.pgpass; nothing of the
    // machine's own PostgreSQL settings may leak in.
    ::setenv("PGPASSFILE", the_server->pgpass_file().c_str(), 1);
    for (const char* name : {"PGPASSWORD", "PGHOST", "PGPORT", "PGUSER", "PGDATABASE", "PGSERVICE",
                             "HILT_FLEET_URL", "HILT_DB"})
      ::unsetenv(name);
  }
  void TearDown() override { the_server.reset(); }
};

const auto* const kEnvironment = ::testing::AddGlobalTestEnvironment(new PostgresEnvironment);

}  // namespace

hilt::testing::PostgresServer* server() { return the_server.get(); }

std::string fresh_database() {
  static std::atomic<int> counter{0};
  const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = "hilt_";
  for (const char c : std::string(test->name()).substr(0, 40))
    name += std::isalnum(static_cast<unsigned char>(c)) ? static_cast<char>(std::tolower(c)) : '_';
  name += "_" + std::to_string(counter++);
  the_server->create_database(name);
  return name;
}

}  // namespace hilt::fleet::testing
