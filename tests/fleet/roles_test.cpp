// `hilt fleet init` against the test's real PostgreSQL 15: the station role syncs (first upload
// and later ones) but cannot change or delete a stored run, nor create anything; the reader role
// reads the fleet's history and writes nothing.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "db/fleet/fleet_error.hpp"
#include "db/fleet/pg.hpp"
#include "tests/fleet/fleet_server.hpp"
#include "tests/fleet/local_station.hpp"

namespace hilt::fleet {
namespace {

using ::testing::HasSubstr;
using testing::server;

struct Shell {
  int code = -1;
  std::string out, err;
};

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

class FleetRoles : public ::testing::Test {
 protected:
  void SetUp() override {
    HILT_NEED_POSTGRES();
    database_ = testing::fresh_database();
    // Roles are the cluster's: one pair per test. The owner (role hilt) may create roles.
    static int n = 0;
    suffix_ = std::to_string(::getpid()) + "_" + std::to_string(++n);
    server()->psql("ALTER ROLE hilt CREATEROLE");
  }
  Shell hilt(const std::string& args) {
    const auto out = station_.dir() / "out.txt", err = station_.dir() / "err.txt";
    const std::string command = "'" + std::string(HILT_EXE) + "' " + args + " >'" + out.string() +
                                "' 2>'" + err.string() + "' </dev/null";
    const int status = std::system(command.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
  }
  // A login for `role` (a password in the server's PGPASSFILE) and its URL on the test database.
  std::string login(const std::string& role) {
    const std::string password = "pw-" + role;
    server()->psql("ALTER ROLE " + role + " PASSWORD '" + password + "'");
    std::ofstream(server()->pgpass_file(), std::ios::app)
        << "127.0.0.1:" << server()->port() << ":*:" << role << ":" << password << '\n';
    return "postgresql://" + role + "@127.0.0.1:" + std::to_string(server()->port()) + "/" +
           database_;
  }
  // The server's error for `sql` run as the role of `url`; empty when it succeeded.
  static std::string refusal(const std::string& url, const std::string& sql) {
    pg::Connection c({url, "test"});
    try {
      c.exec(sql);
      return "";
    } catch (const FleetError& e) {
      return e.what();
    }
  }

  std::string database_, suffix_;
  testing::LocalStation station_;
};

TEST_F(FleetRoles, TheStationRoleSyncsButCannotChangeOrDeleteAStoredRun) {
  const std::string station_role = "st_" + suffix_, reader_role = "rd_" + suffix_;
  const Shell init = hilt("fleet init --url '" + server()->url(database_) + "' --station-role " +
                          station_role + " --reader-role " + reader_role);
  ASSERT_EQ(init.code, 0) << init.err;
  EXPECT_THAT(init.out, HasSubstr("central schema version"));
  EXPECT_THAT(init.out, HasSubstr("role " + station_role));
  // Idempotent: a second init (as a new hilt's would be) changes nothing and succeeds.
  ASSERT_EQ(hilt("fleet init --url '" + server()->url(database_) + "' --station-role " +
                 station_role + " --reader-role " + reader_role)
                .code,
            0);

  const std::string station_url = login(station_role), reader_url = login(reader_role);
  for (int i = 0; i < 2; ++i) station_.add_run();
  const std::string db = "--db '" + station_.path().string() + "'";
  Shell sync = hilt("sync " + db + " --fleet-url '" + station_url + "'");
  ASSERT_EQ(sync.code, 0) << sync.err;
  EXPECT_THAT(sync.out, HasSubstr("synced 2 runs"));
  station_.add_run();  // a later sync: the station's row is updated, the new run inserted
  sync = hilt("sync " + db + " --fleet-url '" + station_url + "'");
  ASSERT_EQ(sync.code, 0) << sync.err;
  EXPECT_THAT(sync.out, HasSubstr("synced 1 runs"));
  EXPECT_EQ(testing::central_count(database_, "SELECT count(*) FROM hilt.runs"), 3);
  const std::int64_t measurements =
      testing::central_count(database_, "SELECT count(*) FROM hilt.measurements");
  ASSERT_GT(measurements, 0);

  for (const std::string sql :
       {"UPDATE hilt.runs SET status = 'passed', reason = 'edited'",
        "UPDATE hilt.measurements SET value = 0", "DELETE FROM hilt.runs",
        "DELETE FROM hilt.measurements", "TRUNCATE hilt.steps",
        "INSERT INTO hilt.runs SELECT * FROM hilt.runs LIMIT 1 ON CONFLICT (uuid) DO UPDATE SET "
        "reason = 'edited'",
        "CREATE TABLE hilt.mine (a int)", "ALTER TABLE hilt.runs ADD COLUMN x int",
        "DROP TABLE hilt.artifacts", "CREATE SCHEMA mine"}) {
    EXPECT_THAT(refusal(station_url, sql), HasSubstr("(SQLSTATE 42501)")) << sql;
  }
  for (const std::string sql :
       {"INSERT INTO hilt.schema_version (version) VALUES (99)", "DELETE FROM hilt.stations"})
    EXPECT_THAT(refusal(reader_url, sql), HasSubstr("(SQLSTATE 42501)")) << sql;
  // Nothing changed on the server.
  EXPECT_EQ(testing::central_count(database_, "SELECT count(*) FROM hilt.runs"), 3);
  EXPECT_EQ(
      testing::central_count(database_, "SELECT count(*) FROM hilt.runs WHERE reason = 'edited'"),
      0);
  EXPECT_EQ(testing::central_count(database_, "SELECT count(*) FROM hilt.measurements"),
            measurements);

  const Shell history = hilt("history --fleet --json --fleet-url '" + reader_url + "'");
  ASSERT_EQ(history.code, 0) << history.err;
  EXPECT_THAT(history.out, HasSubstr(station_.store().station_uuid()));
}

TEST_F(FleetRoles, ARoleNameThatIsNotAPlainIdentifierIsRefused) {
  const Shell init = hilt("fleet init --url '" + server()->url(database_) +
                          "' --station-role 'x\"; DROP TABLE y; --'");
  EXPECT_EQ(init.code, 2);
  EXPECT_THAT(init.err, HasSubstr("--station-role"));
}

}  // namespace
}  // namespace hilt::fleet
