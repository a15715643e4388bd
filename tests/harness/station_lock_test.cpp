// The station lock in one process: keys from the endpoints (not the file), refusal naming the
// holder, release with the holder, and `lock_holders` listing only locks that are held.
#include "harness/station/station_lock.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tests/support/temp_dir.hpp"

namespace hilt::station {
namespace {

using ::testing::HasSubstr;

std::string station_text(const std::string& name, const std::string& host,
                         const std::string& unit) {
  return "station: " + name + "\nturntable:\n  type: modbus_tcp\n  host: " + host +
         "\n  port: 1502\n  unit_id: 1\n  map: TT-MB-1\nunit:\n  link: " + unit +
         "\nsite:\n  latitude_deg: 40.0\n  longitude_deg: 116.0\n  height_m: 50.0\n"
         "  table_zero_azimuth_deg: 0.0\nlimits:\n  outer: {max_rate_dps: 60, max_accel_dps2: "
         "100}\n"
         "  middle: {max_rate_dps: 60, max_accel_dps2: 100}\n"
         "  inner: {max_rate_dps: 60, max_accel_dps2: 100}\n";
}

class StationLockTest : public ::testing::Test {
 protected:
  void SetUp() override { set_lock_directory(tmp_.path() / "locks"); }
  void TearDown() override { set_lock_directory({}); }
  testing::TempDir tmp_{"hilt-lock"};
};

TEST_F(StationLockTest, TwoStationFilesForOneTableAndUnitHaveTheSameKeys) {
  const Station a = parse_station(station_text("bay-1", "127.0.0.1", "tcp:127.0.0.1:4001"), "a");
  const Station b = parse_station(station_text("other", "LOCALHOST", "tcp:localhost:4001"), "b");
  const std::vector<LockedResource> keys = station_resources(a);
  ASSERT_EQ(keys.size(), 2u);
  EXPECT_EQ(keys[0].key, "tcp:127.0.0.1:1502");
  EXPECT_EQ(keys[1].key, "tcp:127.0.0.1:4001");
  EXPECT_EQ(station_resources(b), keys);
  EXPECT_TRUE(station_resources(default_sim_station()).empty());  // the in-process rig
}

TEST_F(StationLockTest, AnAclTableIsKeyedByItsOwnEndpoint) {
  std::string text = station_text("acl-bay", "127.0.0.1", "tcp:127.0.0.1:4001");
  const std::string modbus_table =
      "turntable:\n  type: modbus_tcp\n  host: 127.0.0.1\n  port: 1502\n  unit_id: 1\n  map: "
      "TT-MB-1\n";
  ASSERT_NE(text.find(modbus_table), std::string::npos);
  text.replace(text.find(modbus_table), modbus_table.size(),
               "turntable:\n  type: acl_tcp\n  host: localhost\n  port: 9878\n");
  const std::vector<LockedResource> keys = station_resources(parse_station(text, "acl"));
  ASSERT_EQ(keys.size(), 2u);
  EXPECT_EQ(keys[0].key, "tcp:127.0.0.1:9878");  // not the Modbus endpoint's defaults
  EXPECT_EQ(keys[0].role, "turntable");
}

TEST_F(StationLockTest, ASerialDeviceIsKeyedByItsRealPath) {
  const auto device = tmp_.path() / "ttyUSB7";
  std::ofstream(device) << "";
  const auto by_id = tmp_.path() / "usb-RINS-if00";
  std::filesystem::create_symlink(device, by_id);
  const LockedResource via_link =
      link_resource(rins_io::parse_link_spec("serial:" + by_id.string() + "?baud=460800"));
  const LockedResource direct =
      link_resource(rins_io::parse_link_spec("modbus-rtu:" + device.string()));
  EXPECT_EQ(via_link.key, "serial:" + std::filesystem::canonical(device).string());
  EXPECT_EQ(direct.key, via_link.key);
}

TEST_F(StationLockTest, ASecondTakerIsRefusedNamingTheHolderUntilItLetsGo) {
  const Station station =
      parse_station(station_text("bay-1", "127.0.0.1", "tcp:127.0.0.1:4001"), "a");
  {
    StationLock first = StationLock::take(station_resources(station));
    first.set_run(42);
    const std::vector<LockHolder> holders = lock_holders();
    ASSERT_EQ(holders.size(), 2u);
    EXPECT_EQ(holders[0].pid, ::getpid());
    EXPECT_EQ(holders[0].run, "42");
    EXPECT_EQ(holders[1].role, "unit link");
    try {
      // Only the unit's link, as `hilt capture` takes it: one shared endpoint is enough.
      StationLock::take({link_resource(rins_io::parse_link_spec("tcp:localhost:4001"))});
      FAIL() << "the second taker was not refused";
    } catch (const StationBusy& e) {
      EXPECT_THAT(e.what(), HasSubstr("unit link tcp:127.0.0.1:4001"));
      EXPECT_THAT(e.what(), HasSubstr("pid " + std::to_string(::getpid())));
      EXPECT_THAT(e.what(), HasSubstr("run 42)"));
    }
    EXPECT_EQ(lock_holders().size(), 2u);  // the refused taker left nothing behind
  }
  EXPECT_TRUE(lock_holders().empty());
  EXPECT_NO_THROW(StationLock::take(station_resources(station)));
}

TEST_F(StationLockTest, AKilledHolderLeavesNoLock) {
  const std::vector<LockedResource> table = {{"tcp:127.0.0.1:1502", "turntable"}};
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    StationLock lock = StationLock::take(table);
    const char byte = 1;
    [[maybe_unused]] const ssize_t n = ::write(ready[1], &byte, 1);
    ::pause();
    ::_exit(0);
  }
  char byte = 0;
  ASSERT_EQ(::read(ready[0], &byte, 1), 1);
  EXPECT_THROW(StationLock::take(table), StationBusy);
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  EXPECT_TRUE(lock_holders().empty());
  EXPECT_NO_THROW(StationLock::take(table));
  ::close(ready[0]);
  ::close(ready[1]);
}

}  // namespace
}  // namespace hilt::station
