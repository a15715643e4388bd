// The fleet commands of the hilt executable, run as a user would, against the test's real
// PostgreSQL: hilt run uploads after the run (and passes with the server down), hilt sync and its
// status, hilt history --fleet, hilt trend; kill -9 between the server's commit and the station's
// acknowledgement; passwords never shown.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "db/fleet/central_schema.hpp"
#include "db/sqlite.hpp"
#include "tests/fleet/fleet_server.hpp"
#include "tests/fleet/local_station.hpp"
#include "tests/support/eventually.hpp"

namespace hilt::fleet {
namespace {

using testing::central_count;
using ::testing::HasSubstr;
using testing::LocalStation;
using ::testing::Not;
using testing::server;
using namespace std::chrono_literals;
using hilt::testing::eventually;

constexpr const char* kHilt = HILT_EXE;

struct Result {
  int exit_code = -1;
  std::string out;
  std::string err;
};

std::string read_all(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

class FleetCli : public ::testing::Test {
 protected:
  void SetUp() override {
    HILT_NEED_POSTGRES();
    database_ = testing::fresh_database();
    url_ = server()->url(database_);
  }
  // `hilt ARGS` through the shell, with an environment prefix.
  Result hilt(const std::string& args, const std::string& env = "") {
    const auto out = station_.dir() / "out.txt";
    const auto err = station_.dir() / "err.txt";
    const std::string command = env + " '" + std::string(kHilt) + "' " + args + " >'" +
                                out.string() + "' 2>'" + err.string() + "' </dev/null";
    const int status = std::system(command.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_all(out), read_all(err)};
  }
  std::string db_arg() const { return "--db '" + station_.path().string() + "'"; }
  std::int64_t central(const std::string& sql) { return central_count(database_, sql); }
  std::filesystem::path write(const std::string& name, const std::string& text) {
    const auto path = station_.dir() / name;
    std::ofstream(path) << text;
    return path;
  }

  std::string database_;
  std::string url_;
  LocalStation station_;
};

TEST_F(FleetCli, SyncUploadsThePendingRunsAndStatusShowsTheOutbox) {
  for (int i = 0; i < 3; ++i) station_.add_run();
  Result status = hilt("sync --status " + db_arg());
  EXPECT_EQ(status.exit_code, 0) << status.err;
  EXPECT_THAT(status.out, HasSubstr("pending       3 runs"));
  EXPECT_THAT(status.out, HasSubstr("last success  never"));

  const Result sync = hilt("sync " + db_arg() + " --fleet-url '" + url_ + "'");
  EXPECT_EQ(sync.exit_code, 0) << sync.err;
  EXPECT_THAT(sync.out, HasSubstr("synced 3 runs to postgresql://hilt@127.0.0.1:"));
  EXPECT_THAT(sync.out, HasSubstr("pending 0"));
  EXPECT_EQ(central("SELECT count(*) FROM hilt.runs"), 3);

  // The environment names the server just as well; nothing left to send.
  const Result again = hilt("sync --json " + db_arg(), "HILT_FLEET_URL='" + url_ + "'");
  EXPECT_EQ(again.exit_code, 0) << again.err;
  const nlohmann::json j = nlohmann::json::parse(again.out);
  EXPECT_EQ(j.at("uploaded"), 0);
  EXPECT_EQ(j.at("pending"), 0);

  status = hilt("sync --status --json " + db_arg());
  EXPECT_EQ(status.exit_code, 0) << status.err;
  const nlohmann::json s = nlohmann::json::parse(status.out);
  EXPECT_EQ(s.at("pending"), 0);
  EXPECT_EQ(s.at("station_uuid"), station_.store().station_uuid());
  EXPECT_FALSE(s.at("last_success_utc").is_null());
  EXPECT_THAT(s.at("target").get<std::string>(), HasSubstr("127.0.0.1"));

  // No server named anywhere: a clear error, exit 2.
  const Result none = hilt("sync " + db_arg());
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_THAT(none.err, HasSubstr("HILT_FLEET_URL"));
}

TEST_F(FleetCli, HiltRunPassesWithTheServerDownAndTheNextSyncSendsItOnce) {
  const auto procedure = write("quick.yaml",
                               "procedure: quick\nversion: \"1\"\nsteps:\n"
                               "  - wait: {duration_s: 1}\n");
  const std::string run = "run '" + procedure.string() + "' " + db_arg() +
                          " --unit SN-Q --yes --sim-time-scale 20 --fleet-url '" + url_ + "'";
  server()->stop();
  const Result offline = hilt(run);
  server()->start();
  EXPECT_EQ(offline.exit_code, 0) << offline.err;
  EXPECT_THAT(offline.out, HasSubstr("PASS"));
  EXPECT_THAT(offline.err, HasSubstr("fleet: warning: not uploaded now"));
  EXPECT_EQ(station_.store().fleet_sync_status().pending, 1u);
  EXPECT_THAT(station_.store().fleet_sync_status().last_error, HasSubstr("cannot connect"));

  // The next run uploads itself and the one before.
  const Result online = hilt(run);
  EXPECT_EQ(online.exit_code, 0) << online.err;
  EXPECT_THAT(online.err, HasSubstr("uploaded to postgresql://hilt@127.0.0.1"));
  EXPECT_THAT(online.err, HasSubstr("with 1 earlier runs"));
  EXPECT_EQ(central("SELECT count(*) FROM hilt.runs WHERE unit_serial = 'SN-Q'"), 2);
  EXPECT_EQ(station_.store().fleet_sync_status().pending, 0u);
  EXPECT_EQ(hilt("sync " + db_arg() + " --fleet-url '" + url_ + "'").exit_code, 0);
  EXPECT_EQ(central("SELECT count(DISTINCT uuid) FROM hilt.runs"), 2);
}

// kill -9 of hilt sync after the server committed the runs and before the station recorded that:
// the station's database is held locked by this test, so the acknowledgement waits.
TEST_F(FleetCli, KilledBetweenTheServersCommitAndTheAcknowledgementNoDuplicate) {
  for (int i = 0; i < 5; ++i) station_.add_run();
  {
    pg::Connection c = testing::connect(database_);
    ensure_central_schema(c, SchemaUse::write);  // so that the test can count from the start
  }
  db::sqlite::Database lock(station_.path(), SQLITE_OPEN_READWRITE);
  lock.exec("BEGIN IMMEDIATE");  // every other writer waits (busy timeout), readers go on

  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const std::string db = station_.path().string();
    const std::string log = (station_.dir() / "killed.txt").string();
    ::freopen(log.c_str(), "w", stdout);
    ::freopen(log.c_str(), "a", stderr);
    ::execl(kHilt, kHilt, "sync", "--db", db.c_str(), "--fleet-url", url_.c_str(), nullptr);
    ::_exit(127);
  }
  const bool committed =
      eventually([&] { return central("SELECT count(*) FROM hilt.runs") == 5; }, 20s);
  int status = 0;
  EXPECT_EQ(::waitpid(child, &status, WNOHANG), 0) << "hilt sync ended before it was killed";
  ::kill(child, SIGKILL);
  ::waitpid(child, &status, 0);
  lock.exec("ROLLBACK");
  ASSERT_TRUE(committed) << read_all(station_.dir() / "killed.txt");
  EXPECT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(station_.store().fleet_sync_status().pending, 5u);  // nothing acknowledged

  const Result next = hilt("sync --json " + db_arg() + " --fleet-url '" + url_ + "'");
  EXPECT_EQ(next.exit_code, 0) << next.err;
  const nlohmann::json j = nlohmann::json::parse(next.out);
  EXPECT_EQ(j.at("uploaded"), 5);
  EXPECT_EQ(j.at("already_there"), 5);
  EXPECT_EQ(central("SELECT count(*) FROM hilt.runs"), 5);
  EXPECT_EQ(central("SELECT count(*) FROM hilt.measurements"),
            station_.count("SELECT count(*) FROM measurements"));
  EXPECT_EQ(station_.store().fleet_sync_status().pending, 0u);
}

TEST_F(FleetCli, PasswordsNeverShowAndAStationFileMayNotHoldOne) {
  station_.add_run();
  const std::string secret = "S3cr3t-never-shown";
  const std::string with_password = "postgresql://hilt:" + secret +
                                    "@127.0.0.1:" + std::to_string(server()->port()) + "/" +
                                    database_;
  // A wrong password in the URL: refused by the server, the message names no password.
  Result wrong = hilt("sync " + db_arg(), "HILT_FLEET_URL='" + with_password + "'");
  EXPECT_EQ(wrong.exit_code, 2);
  EXPECT_THAT(wrong.err, HasSubstr("password authentication failed"));
  EXPECT_THAT(wrong.out + wrong.err, Not(HasSubstr(secret)));
  // The right one from PGPASSWORD (no pgpass file), in the environment only.
  const Result right = hilt("sync " + db_arg() + " --fleet-url '" + url_ + "'",
                            "PGPASSFILE=/nonexistent PGPASSWORD='" +
                                std::string(hilt::testing::PostgresServer::kPassword) + "'");
  EXPECT_EQ(right.exit_code, 0) << right.err;
  EXPECT_THAT(right.out + right.err, Not(HasSubstr(hilt::testing::PostgresServer::kPassword)));
  const Result status = hilt("sync --status --json " + db_arg());
  EXPECT_THAT(status.out, Not(HasSubstr(secret)));
  EXPECT_EQ(station_.snapshot().find(secret), std::string::npos);
  {
    db::sqlite::Database db(station_.path(), SQLITE_OPEN_READONLY);
    db::sqlite::Statement q(db, "SELECT target || last_error FROM fleet_sync");
    ASSERT_TRUE(q.step());
    EXPECT_THAT(q.get_text(0), Not(HasSubstr(secret)));
  }

  // A station file with a password in its fleet url is refused (its text and hash are recorded
  // with every run), without repeating the password.
  const auto station = write("station.yaml",
                             "station: lab-1\nturntable: {kind: sim}\nunit: {link: sim}\n"
                             "site: {lat_deg: 48.1, lon_deg: 11.6, height_m: 520}\n"
                             "limits: {}\nfleet: {url: '" +
                                 with_password + "'}\n");
  const Result refused = hilt("sync " + db_arg() + " --station '" + station.string() + "'");
  EXPECT_EQ(refused.exit_code, 2) << refused.out;
  EXPECT_THAT(refused.err, HasSubstr("station.yaml:6"));
  EXPECT_THAT(refused.err, HasSubstr("password"));
  EXPECT_THAT(refused.err, Not(HasSubstr(secret)));
}

TEST_F(FleetCli, HistoryAndTrendOfTheFleet) {
  for (int i = 0; i < 12; ++i)
    station_.add_run({.serial = "U" + std::to_string(i),
                      .dt_ge_s = i == 9 ? 9e-4 : 3e-4 + 1e-6 * (i % 3),
                      .start_utc = "2026-05-" + std::string(i < 9 ? "0" : "") +
                                   std::to_string(i + 1) + "T08:00:00.000Z"});
  LocalStation other;
  other.add_run({.serial = "X1", .start_utc = "2026-05-20T08:00:00.000Z", .station = "lab-2"});
  ASSERT_EQ(hilt("sync " + db_arg() + " --fleet-url '" + url_ + "'").exit_code, 0);
  ASSERT_EQ(hilt("sync --db '" + other.path().string() + "' --fleet-url '" + url_ + "'").exit_code,
            0);
  const std::string env = "HILT_FLEET_URL='" + url_ + "'";

  Result history = hilt("history --fleet --json", env);
  ASSERT_EQ(history.exit_code, 0) << history.err;
  nlohmann::json runs = nlohmann::json::parse(history.out);
  ASSERT_EQ(runs.size(), 13u);
  EXPECT_EQ(runs[0].at("unit"), "X1");
  EXPECT_EQ(runs[0].at("station"), "lab-2");
  for (const char* field : {"id", "start_utc", "end_utc", "unit", "unit_model", "procedure",
                            "procedure_version", "operator", "status", "reason", "verdicts", "uuid",
                            "station_uuid", "start_at", "received_at"})
    EXPECT_TRUE(runs[0].contains(field)) << field;
  history = hilt("history --fleet --station lab-1 --since 2026-05-10 --json", env);
  ASSERT_EQ(history.exit_code, 0) << history.err;
  EXPECT_EQ(nlohmann::json::parse(history.out).size(), 3u);
  history = hilt("history --fleet --unit U3", env);
  EXPECT_THAT(history.out, HasSubstr("U3"));
  EXPECT_THAT(history.out, HasSubstr("lab-1"));
  EXPECT_THAT(history.out, Not(HasSubstr("U4")));

  const std::string chart = (station_.dir() / "trend.svg").string();
  const std::string page = (station_.dir() / "trend.html").string();
  Result trend = hilt(
      "trend dt_ge_s --fleet --step 'estimate asynchronies' --station lab-1 "
      "--svg '" +
          chart + "' --html '" + page + "'",
      env);
  ASSERT_EQ(trend.exit_code, 0) << trend.err;
  EXPECT_THAT(trend.out, HasSubstr("12 values"));
  EXPECT_THAT(trend.out, HasSubstr("U9"));  // the one out of control
  EXPECT_THAT(read_all(chart), HasSubstr("<svg"));
  EXPECT_THAT(read_all(page), HasSubstr("U9"));
  trend = hilt("trend dt_ge_s --fleet --step 'estimate asynchronies' --json", env);
  ASSERT_EQ(trend.exit_code, 0) << trend.err;
  const nlohmann::json t = nlohmann::json::parse(trend.out);
  EXPECT_EQ(t.at("points").size(), 13u);
  EXPECT_EQ(t.at("out_of_control"), 1);
  // The station's own database gives its own chart.
  trend = hilt("trend dt_ge_s --step 'estimate asynchronies' --json " + db_arg());
  ASSERT_EQ(trend.exit_code, 0) << trend.err;
  EXPECT_EQ(nlohmann::json::parse(trend.out).at("points").size(), 12u);

  const Result unknown = hilt("trend dt_gx_s --fleet", env);
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_THAT(unknown.err, HasSubstr("dt_ge_s"));
}

}  // namespace
}  // namespace hilt::fleet
