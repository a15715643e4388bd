// A station's sockets: `unit:` is socket A alone; `units:` lists a fixture's sockets with their
// links and mountings (docs/batch.md); every bad socket list is an InputError naming FILE:LINE.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "core/error.hpp"
#include "harness/station/station.hpp"
#include "harness/station/station_lock.hpp"

namespace hilt::station {
namespace {

using ::testing::HasSubstr;

constexpr std::string_view kHead = R"(station: fixture-4
turntable: {type: modbus_tcp, host: 127.0.0.1, port: 1502}
site: {latitude_deg: 45, longitude_deg: 7, height_m: 250, table_zero_azimuth_deg: 10}
limits:
  outer: {max_rate_dps: 60, max_accel_dps2: 100}
  middle: {max_rate_dps: 30, max_accel_dps2: 50}
  inner: {max_rate_dps: 60, max_accel_dps2: 100}
)";

Station parse(std::string_view units) {
  return parse_station(std::string(kHead) + std::string(units), "fx.yaml");
}

std::string error_of(std::string_view units) {
  try {
    parse(units);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(StationUnits, AUnitIsSocketAAloneWithNoMounting) {
  const Station s = parse("unit: {link: 'tcp:127.0.0.1:4001'}\n");
  ASSERT_EQ(s.sockets.size(), 1u);
  EXPECT_EQ(s.sockets[0].name, "A");
  EXPECT_EQ(s.sockets[0].link, "tcp:127.0.0.1:4001");
  EXPECT_TRUE(s.sockets[0].mounting.is_zero());
  EXPECT_EQ(s.unit_link, "tcp:127.0.0.1:4001");
}

TEST(StationUnits, UnitsListSocketsInOrderWithMixedLinksAndMountings) {
  const Station s = parse(R"(units:
  - {socket: A, link: 'tcp:127.0.0.1:4001'}
  - {socket: B, link: 'serial:/dev/ttyUSB1?baud=921600', mounting: {yaw_deg: 90}}
  - {socket: C, link: 'modbus-tcp:127.0.0.1:1503?unit=2', mounting: {yaw_deg: 180, pitch_deg: 0, roll_deg: -90}}
unit_grade: {gyro_arw_dpsh: 0.001}
)");
  ASSERT_EQ(s.sockets.size(), 3u);
  EXPECT_EQ(s.sockets[1].name, "B");
  EXPECT_EQ(s.sockets[1].mounting.yaw_deg, 90);
  EXPECT_EQ(s.sockets[2].link, "modbus-tcp:127.0.0.1:1503?unit=2");
  EXPECT_EQ(s.sockets[2].mounting.roll_deg, -90);
  EXPECT_EQ(s.unit_link, "tcp:127.0.0.1:4001");  // socket A's
  EXPECT_EQ(s.unit_grade.gyro_arw_dpsh, 0.001);
  // The station lock takes every socket's line, named by socket.
  const std::vector<LockedResource> locked = station_resources(s);
  ASSERT_EQ(locked.size(), 4u);  // the table and three unit links
  EXPECT_EQ(locked[3].role, "unit link of socket C");
}

TEST(StationUnits, BadSocketListsNameTheLineAndTheProblem) {
  EXPECT_THAT(error_of("unit: {link: sim}\nunits:\n  - {socket: A, link: sim}\n"),
              HasSubstr("give unit: (one unit) or units: (a fixture's sockets), not both"));
  EXPECT_THAT(error_of("units: []\n"), HasSubstr("fx.yaml:8:8: units must be a list of 1 to 16"));
  EXPECT_THAT(error_of("units:\n  - {socket: A, link: 'tcp:127.0.0.1:1'}\n"
                       "  - {socket: A, link: 'tcp:127.0.0.1:2'}\n"),
              HasSubstr("fx.yaml:10:14: units[1].socket 'A' is given twice"));
  EXPECT_THAT(error_of("units:\n  - {socket: A, link: 'tcp:127.0.0.1:1'}\n"
                       "  - {socket: B, link: 'tcp:127.0.0.1:1'}\n"),
              HasSubstr("units[1].link 'tcp:127.0.0.1:1' is another socket's too"));
  EXPECT_THAT(error_of("units:\n  - {socket: ab, link: sim}\n"),
              HasSubstr("units[0].socket 'ab' must be one letter A-Z or digit"));
  EXPECT_THAT(error_of("units:\n  - {socket: A, link: sim}\n  - {socket: B, link: 'tcp:h:1'}\n"),
              HasSubstr("give every socket link 'sim', or none"));
  EXPECT_THAT(error_of("units:\n  - {socket: A, link: sim, mounting: {yaw_deg: 400}}\n"),
              HasSubstr("units[0].mounting.yaw_deg"));
  EXPECT_THAT(error_of("units:\n  - {socket: A, link: sim, mounting: {tilt: 1}}\n"),
              HasSubstr("tilt"));
  EXPECT_THAT(error_of("units:\n  - {socket: A, link: 'nope:1'}\n"), HasSubstr("units[0].link"));
  EXPECT_THAT(error_of("units:\n  - {link: sim}\n"), HasSubstr("socket"));
  EXPECT_THAT(error_of("unit: {link: sim}\nunit_grade: {gyro_arw_dpsh: 0.001}\n"),
              HasSubstr("unit_grade goes with units:"));
}

TEST(StationUnits, TheShippedBatchStationLoads) {
  const Station s =
      load_station(std::filesystem::path(HILT_SOURCE_DIR) / "stations/sim-batch.yaml");
  ASSERT_EQ(s.sockets.size(), 4u);
  EXPECT_EQ(s.sockets[3].name, "D");
  EXPECT_TRUE(s.sockets[3].link.starts_with("modbus-tcp:"));
}

}  // namespace
}  // namespace hilt::station
