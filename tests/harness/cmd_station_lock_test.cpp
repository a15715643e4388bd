// Two terminals on one station (hilt sim behind Modbus TCP and a TCP unit line): while a run
// holds it, a second `hilt run` (another unit, another database) and `hilt turntable move` are
// refused at once naming the holder's pid and run id, `hilt turntable status` still reads, and the
// first run passes; after kill -9 of a run a new one takes the station at once.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "tests/integration/hilt_sim_fixture.hpp"

namespace hilt {
namespace {

class StationLockCli : public HiltSimRunTest {
 protected:
  UnitLine unit_line() const override { return UnitLine::kTcp; }
  bool quick_foreign_master_watch() const override { return true; }

  testing::ChildOptions env() const {
    return {.env = {"HILT_LOCK_DIR=" + (dir_ / "locks").string()}};
  }
  std::vector<std::string> run_on(const std::string& db, const std::string& unit) const {
    return {kHilt, "run",        kCiDrill, "--station", station_.string(), "--db", db, "--unit",
            unit,  "--operator", "ci",     "--yes"};
  }
  std::string lock_status() const {
    ChildProcess status({kHilt, "lock", "--status", "--station", station_.string()}, env());
    status.wait(10s);
    return status.out();
  }
  // Waits until the holder has recorded its run in its lock.
  void expect_held_by_run(const ChildProcess& holder, const std::string& run) {
    std::string status;
    ASSERT_TRUE(eventually(
        [&] {
          status = lock_status();
          return status.find("pid " + std::to_string(holder.pid())) != std::string::npos &&
                 status.find("run " + run + ")") != std::string::npos;
        },
        60s, 100ms))
        << status << holder.err();
  }
  // A refused command: exit 2 within 2 s, naming the holder.
  void expect_refused(const std::vector<std::string>& args, const ChildProcess& holder) {
    const auto start = std::chrono::steady_clock::now();
    ChildProcess refused(args, env());
    const std::optional<int> code = refused.wait(10s);
    const double took_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ASSERT_TRUE(code) << "not refused at once";
    EXPECT_EQ(*code, 2) << refused.err();
    EXPECT_LT(took_s, 2.0);
    EXPECT_THAT(refused.err(), HasSubstr("the station is in use"));
    EXPECT_THAT(refused.err(), HasSubstr("pid " + std::to_string(holder.pid())));
    EXPECT_THAT(refused.err(), HasSubstr("run 1)"));
    EXPECT_THAT(refused.err(), HasSubstr("`hilt run " + kCiDrill));
  }
};

TEST_F(StationLockCli, ASecondRunAndAMoveAreRefusedWhileTheFirstRunPasses) {
  ChildProcess first(run_on(db_.string(), "TWO-A"), env());
  expect_held_by_run(first, "1");

  const std::filesystem::path other_db = dir_ / "other.db";
  expect_refused(run_on(other_db.string(), "TWO-B"), first);
  EXPECT_FALSE(std::filesystem::exists(other_db));  // refused before anything was recorded
  expect_refused({kHilt, "turntable", "--station", station_.string(), "move", "inner", "10"},
                 first);
  ChildProcess status({kHilt, "turntable", "--station", station_.string(), "status", "--json"},
                      env());
  EXPECT_EQ(status.wait(10s), 0) << status.err();  // reading takes no lock

  const std::optional<int> code = first.wait(300s);
  ASSERT_TRUE(code) << "the first run did not finish";
  EXPECT_EQ(*code, 0) << first.out() << first.err();
  EXPECT_THAT(first.out(), HasSubstr("\nPASS\n"));
  EXPECT_THAT(lock_status(), HasSubstr("no station lock held"));
}

TEST_F(StationLockCli, KillNineOfTheHolderFreesTheStationAtOnce) {
  ChildProcess first(run_on(db_.string(), "TWO-A"), env());
  expect_held_by_run(first, "1");
  first.signal(SIGKILL);
  ASSERT_EQ(first.wait(5s), 128 + SIGKILL);

  ChildProcess next(run_on((dir_ / "next.db").string(), "TWO-C"), env());
  EXPECT_TRUE(eventually(
      [&] { return next.err().find("hilt run: run 1: ci-drill") != std::string::npos; }, 10s, 50ms))
      << next.err();
  EXPECT_THAT(lock_status(), HasSubstr("pid " + std::to_string(next.pid())));
  next.signal(SIGTERM);
  EXPECT_TRUE(next.wait(60s));
}

}  // namespace
}  // namespace hilt
