// Station files: the shipped examples parse to what they say; every kind of bad input is an
// InputError with FILE:LINE:COL and the field's name.
#include "harness/station/station.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/diagnostics.hpp"
#include "core/error.hpp"
#include "core/sha256.hpp"

namespace hilt::station {
namespace {

using ::testing::ElementsAre;
using ::testing::EndsWith;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using turntable::Axis;
using turntable::RegisterType;
using turntable::WordOrder;

const std::filesystem::path kStations = std::filesystem::path(HILT_SOURCE_DIR) / "stations";

constexpr std::string_view kMinimalTcp = R"(station: t1
turntable:
  type: modbus_tcp
  host: 127.0.0.1
  port: 1502
unit:
  link: tcp:127.0.0.1:4001
site: {latitude_deg: 45, longitude_deg: 7, height_m: 250, table_zero_azimuth_deg: 10}
limits:
  outer: {max_rate_dps: 60, max_accel_dps2: 100}
  middle: {max_rate_dps: 30, max_accel_dps2: 50}
  inner: {max_rate_dps: 60, max_accel_dps2: 100}
)";

// The error message of parsing `text` (empty when it parses).
std::string error_of(std::string_view text) {
  try {
    parse_station(text, "st.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string replace(std::string_view text, const std::string& from, const std::string& to) {
  std::string s(text);
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  s.replace(pos, from.size(), to);
  return s;
}

void expect_same_map(const turntable::RegisterMap& a, const turntable::RegisterMap& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.word_order, b.word_order);
  EXPECT_EQ(a.status_address, b.status_address);
  EXPECT_EQ(a.fault_code_address, b.fault_code_address);
  EXPECT_EQ(a.heartbeat_address, b.heartbeat_address);
  EXPECT_EQ(a.command_address, b.command_address);
  EXPECT_EQ(a.axis_count_address, b.axis_count_address);
  EXPECT_EQ(a.firmware_address, b.firmware_address);
  EXPECT_EQ(a.heartbeat_period_s, b.heartbeat_period_s);
  EXPECT_EQ(a.status_bits.remote_enabled, b.status_bits.remote_enabled);
  EXPECT_EQ(a.status_bits.emergency_stop, b.status_bits.emergency_stop);
  EXPECT_EQ(a.commands.execute, b.commands.execute);
  EXPECT_EQ(a.commands.clear_fault, b.commands.clear_fault);
  EXPECT_EQ(a.modes.rate, b.modes.rate);
  EXPECT_EQ(a.fault_names, b.fault_names);
  for (std::size_t k = 0; k < 3; ++k) {
    const auto& x = a.axes[k];
    const auto& y = b.axes[k];
    EXPECT_EQ(x.mode_address, y.mode_address) << k;
    EXPECT_EQ(x.target_position.address, y.target_position.address) << k;
    EXPECT_EQ(x.target_rate.address, y.target_rate.address) << k;
    EXPECT_EQ(x.max_rate.address, y.max_rate.address) << k;
    EXPECT_EQ(x.accel.address, y.accel.address) << k;
    EXPECT_EQ(x.actual_position.address, y.actual_position.address) << k;
    EXPECT_EQ(x.actual_rate.address, y.actual_rate.address) << k;
    EXPECT_EQ(x.actual_rate.type, y.actual_rate.type) << k;
    EXPECT_EQ(x.status_address, y.status_address) << k;
    EXPECT_EQ(x.sign, y.sign) << k;
  }
}

TEST(Station, ReferenceTcpFileSpellsOutTheBuiltInMap) {
  const Station s = load_station(kStations / "reference-tcp.yaml");
  EXPECT_EQ(s.id, "lab3-table1");
  EXPECT_EQ(s.turntable.kind, TurntableKind::kModbusTcp);
  EXPECT_EQ(s.turntable.modbus.endpoint.host, "192.168.10.20");
  EXPECT_EQ(s.turntable.modbus.endpoint.port, 502);
  EXPECT_EQ(s.turntable.modbus.unit_id, 1);
  EXPECT_DOUBLE_EQ(s.turntable.modbus.response_timeout_s, 0.5);
  EXPECT_EQ(s.turntable.modbus.retries, 2);
  expect_same_map(s.turntable.modbus.map, turntable::tt_mb_1_map());
  EXPECT_EQ(s.unit_link, "serial:/dev/ttyUSB0?baud=460800");
  EXPECT_DOUBLE_EQ(s.site.table_zero_azimuth_deg, 12.35);
  EXPECT_DOUBLE_EQ(s.limits.axes[1].max_rate_dps, 30);
  EXPECT_DOUBLE_EQ(s.limits.axes[1].max_accel_dps2, 50);
  EXPECT_DOUBLE_EQ(modbus_options(s).limits.axes[1].max_rate_dps, 30);
  EXPECT_EQ(s.sha256, sha256_file_hex(kStations / "reference-tcp.yaml"));
  EXPECT_EQ(s.sha256, sha256_hex(s.text));
}

TEST(Station, ShippedFilesAllLoad) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kStations)) {
    if (entry.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW(load_station(entry.path())) << entry.path();
    ++count;
  }
  EXPECT_GE(count, 4);
  const Station rtu = load_station(kStations / "reference-rtu.yaml");
  EXPECT_EQ(rtu.turntable.kind, TurntableKind::kModbusRtu);
  EXPECT_EQ(rtu.turntable.modbus.endpoint.device, "/dev/ttyUSB1");
  EXPECT_EQ(rtu.turntable.modbus.endpoint.baud, 19200);
  EXPECT_EQ(rtu.turntable.modbus.endpoint.parity, 'E');
}

TEST(Station, AclFilesSayEveryChoiceAndDefaultToTheInterfaceDocument) {
  const Station tcp = load_station(kStations / "sim-acl.yaml");
  EXPECT_EQ(tcp.turntable.kind, TurntableKind::kAclTcp);
  EXPECT_TRUE(is_acl(tcp.turntable.kind));
  const turntable::AclOptions a = acl_options(tcp);
  EXPECT_EQ(a.transport, turntable::AclTransport::kTcp);
  EXPECT_EQ(a.host, "127.0.0.1");
  EXPECT_EQ(a.port, 9878);
  EXPECT_EQ(a.axes, (std::array<int, 3>{1, 2, 3}));
  EXPECT_EQ(a.framing, turntable::AclFraming::kPrefixed);
  EXPECT_EQ(a.terminator, turntable::AclTerminator::kCrLf);
  EXPECT_DOUBLE_EQ(a.window_deg, 0.002);
  EXPECT_DOUBLE_EQ(a.dwell_s, 0.1);
  EXPECT_TRUE(a.keeper);
  EXPECT_DOUBLE_EQ(a.limits.axes[2].max_rate_dps, 60);
  const Station serial = load_station(kStations / "sim-acl-serial.yaml");
  EXPECT_EQ(serial.turntable.kind, TurntableKind::kAclSerial);
  EXPECT_EQ(serial.turntable.acl.device, "/tmp/hilt-sim-acl");
  EXPECT_EQ(serial.turntable.acl.baud, 9600);
  // The defaults when a field is left out: part A's.
  const Station minimal = parse_station(
      "station: a\nturntable:\n  type: acl_tcp\n  host: 10.0.0.5\n"
      "  axes: {outer: 1, inner: 2}\nunit:\n  link: tcp:127.0.0.1:4001\n"
      "site: {latitude_deg: 1, longitude_deg: 2, height_m: 3, table_zero_azimuth_deg: 0}\n"
      "limits:\n  outer: {max_rate_dps: 1, max_accel_dps2: 1}\n"
      "  middle: {max_rate_dps: 1, max_accel_dps2: 1}\n"
      "  inner: {max_rate_dps: 1, max_accel_dps2: 1}\n",
      "a.yaml");
  const turntable::AclOptions m = minimal.turntable.acl;
  EXPECT_EQ(m.port, 9878);
  EXPECT_EQ(m.axes, (std::array<int, 3>{1, 0, 2}));  // a 2-axis table: no middle
  EXPECT_EQ(m.framing, turntable::AclFraming::kPrefixed);
  EXPECT_EQ(m.byte_order, turntable::AclByteOrder::kLittle);
  EXPECT_EQ(m.trailer, turntable::AclTrailer::kNone);
  EXPECT_EQ(m.terminator, turntable::AclTerminator::kCrLf);
  EXPECT_FALSE(m.reset_with_axis);
  EXPECT_FALSE(m.reset_faulted_on_enable);
  EXPECT_EQ(m.profile_limits, turntable::AclOptions::ProfileLimits::kLegacy);
  EXPECT_EQ(
      parse_station(replace(default_sim_station().text, "type: simulated", "type: sim"), "b.yaml")
          .turntable.kind,
      TurntableKind::kSimulated);
}

TEST(Station, BadAclFieldsNameFileLineAndValue) {
  const std::string base =
      "station: a\nturntable:\n  type: acl_tcp\n  host: h\n  framing: binary\n"
      "  axes: {outer: 1, middle: 1, inner: 2}\nunit:\n  link: tcp:127.0.0.1:4001\n"
      "site: {latitude_deg: 1, longitude_deg: 2, height_m: 3, table_zero_azimuth_deg: 0}\n"
      "limits:\n  outer: {max_rate_dps: 1, max_accel_dps2: 1}\n"
      "  middle: {max_rate_dps: 1, max_accel_dps2: 1}\n"
      "  inner: {max_rate_dps: 1, max_accel_dps2: 1}\n";
  try {
    parse_station(base, "st.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("st.yaml:5:12: turntable.framing must be prefixed or line, "
                                    "not 'binary'"));
    EXPECT_THAT(e.what(), HasSubstr("turntable.axes: outer and middle are both axis 1"));
  }
}

TEST(Station, DefaultSimStationIsTracedLikeAFile) {
  const Station s = default_sim_station();
  EXPECT_EQ(s.id, "sim");
  EXPECT_EQ(s.turntable.kind, TurntableKind::kSimulated);
  EXPECT_EQ(s.unit_link, "sim");
  EXPECT_EQ(s.source, "<built-in>");
  EXPECT_EQ(s.sha256, sha256_hex(s.text));
  EXPECT_GT(s.limits.axes[2].max_rate_dps, 12.0);  // the acceptance procedure's fastest rate
  const Station file = load_station(kStations / "sim.yaml");
  EXPECT_EQ(file.limits.axes[0].max_rate_dps, s.limits.axes[0].max_rate_dps);
}

TEST(Station, MinimalTcpStationTakesDefaults) {
  const Station s = parse_station(kMinimalTcp, "st.yaml");
  EXPECT_EQ(s.turntable.modbus.unit_id, 1);
  EXPECT_DOUBLE_EQ(s.turntable.modbus.response_timeout_s, 0.5);
  EXPECT_EQ(s.turntable.modbus.map.name, "TT-MB-1");
  EXPECT_EQ(s.turntable.modbus.endpoint.port, 1502);
  EXPECT_EQ(s.source, "st.yaml");
}

TEST(Station, ProceduresListTheOperatorsChoicesWithTheDefault) {
  const Station all = parse_station(kMinimalTcp, "st.yaml");
  EXPECT_THAT(all.procedures.allowed,
              ::testing::ElementsAre("acceptance", "ci-acceptance", "characterisation"));
  EXPECT_EQ(all.procedures.default_name, "acceptance");
  const Station two = parse_station(
      std::string(kMinimalTcp) + "procedures: {allowed: [ci-acceptance, acceptance]}\n", "st.yaml");
  EXPECT_THAT(two.procedures.allowed, ::testing::ElementsAre("ci-acceptance", "acceptance"));
  EXPECT_EQ(two.procedures.default_name, "ci-acceptance");  // the first, when none is named
  const Station named = parse_station(
      std::string(kMinimalTcp) + "procedures: {allowed: [a, b], default: b}\n", "st.yaml");
  EXPECT_EQ(named.procedures.default_name, "b");
  EXPECT_THAT(error_of(std::string(kMinimalTcp) + "procedures: {allowed: [a], default: z}\n"),
              HasSubstr("st.yaml:13:37: procedures.default 'z' is not in procedures.allowed (a)"));
  EXPECT_THAT(error_of(std::string(kMinimalTcp) + "procedures: {allowed: []}\n"),
              HasSubstr("st.yaml:13:23: procedures.allowed must be a non-empty list"));
}

TEST(Station, MapBasedOnTtMb1OverridesOnlyWhatItSays) {
  const std::string text =
      replace(kMinimalTcp, "  port: 1502\n",
              "  port: 1502\n  map:\n    base: TT-MB-1\n    word_order: CDAB\n"
              "    axes:\n      inner:\n        sign: -1\n"
              "        actual_position: {address: 150, type: i32, scale: 0.0001}\n");
  const Station s = parse_station(text, "st.yaml");
  const auto& map = s.turntable.modbus.map;
  EXPECT_EQ(map.word_order, WordOrder::kCDAB);
  EXPECT_EQ(map.axes[2].sign, -1);
  EXPECT_EQ(map.axes[2].actual_position.type, RegisterType::kI32);
  EXPECT_DOUBLE_EQ(map.axes[2].actual_position.scale, 1e-4);
  EXPECT_EQ(map.axes[2].actual_rate.address, 152);  // kept from TT-MB-1
  EXPECT_EQ(map.axes[0].mode_address, 100);
}

TEST(Station, ErrorsNameFileLineColumnAndField) {
  // Unknown key, at its own position.
  EXPECT_THAT(error_of(replace(kMinimalTcp, "  port: 1502", "  port: 1502\n  prot: 3")),
              HasSubstr("st.yaml:6:3: unknown field 'prot' in turntable (known: "));
  // Missing field: reported at the mapping that lacks it.
  EXPECT_THAT(error_of(replace(kMinimalTcp, "  host: 127.0.0.1\n", "")),
              HasSubstr("st.yaml:3:3: turntable needs the field 'host'"));
  // Mistyped.
  EXPECT_THAT(error_of(replace(kMinimalTcp, "port: 1502", "port: fifteen")),
              HasSubstr("st.yaml:5:9: turntable.port must be a whole number, not 'fifteen'"));
  // Out of range.
  EXPECT_THAT(error_of(replace(kMinimalTcp, "latitude_deg: 45", "latitude_deg: 95")),
              HasSubstr("st.yaml:8:22: site.latitude_deg = 95 deg is outside -90 .. 90 deg"));
  EXPECT_THAT(
      error_of(replace(kMinimalTcp, "middle: {max_rate_dps: 30", "middle: {max_rate_dps: -30")),
      HasSubstr("st.yaml:11:26: limits.middle.max_rate_dps = -30 deg/s is outside 1e-06 .. "
                "10000 deg/s"));
  EXPECT_THAT(
      error_of(replace(kMinimalTcp, "  inner: {max_rate_dps: 60, max_accel_dps2: 100}\n", "")),
      HasSubstr("st.yaml:10:3: limits needs the field 'inner'"));
  EXPECT_THAT(error_of(replace(kMinimalTcp, "type: modbus_tcp", "type: modbus_udp")),
              HasSubstr("st.yaml:3:9: turntable.type must be simulated, sim, modbus_tcp, "
                        "modbus_rtu, acl_tcp or acl_serial, "
                        "not 'modbus_udp'"));
  EXPECT_THAT(error_of(replace(kMinimalTcp, "tcp:127.0.0.1:4001", "tcp:127.0.0.1")),
              HasSubstr("st.yaml:7:9: unit.link: bad link spec 'tcp:127.0.0.1': expected "
                        "tcp:HOST:PORT\n"));
  EXPECT_THAT(error_of(replace(kMinimalTcp, "tcp:127.0.0.1:4001", "usb:3")),
              HasSubstr("st.yaml:7:9: unit.link: bad link spec 'usb:3': expected serial:"));
  EXPECT_THAT(error_of(replace(kMinimalTcp, "station: t1", "station: t1\nstation: t2")),
              HasSubstr("st.yaml:2:1: duplicate field 'station' in the station file"));
  // YAML syntax errors keep the parser's position.
  EXPECT_THAT(error_of("station: [unclosed\n"), HasSubstr("st.yaml:"));
  EXPECT_THAT(error_of(""), HasSubstr("st.yaml"));
}

TEST(Station, ThreeProblemsOnThreeLinesComeInFileOrderWithACount) {
  // The limits come first in this file but are read last: the report is in file order.
  constexpr std::string_view kText = R"(station: t1
limits:
  outer: {max_rate_dps: 60, max_accel_dps2: 100}
  middle: {max_rate_dps: 0, max_accel_dps2: 50}
  inner: {max_rate_dps: 60, max_accel_dps2: 100}
turntable: {type: modbus_tcp, host: 127.0.0.1, port: fifteen}
unit:
  link: usb:3
site: {latitude_deg: 45, longitude_deg: 7, height_m: 250, table_zero_azimuth_deg: 10}
)";
  try {
    parse_station(kText, "st.yaml");
    FAIL() << "no error";
  } catch (const InputFileError& e) {
    EXPECT_THAT(
        e.problems(),
        ElementsAre("st.yaml:4:26: limits.middle.max_rate_dps = 0 deg/s is outside 1e-06 "
                    ".. 10000 deg/s",
                    "st.yaml:6:54: turntable.port must be a whole number, not 'fifteen'",
                    StartsWith("st.yaml:8:9: unit.link: bad link spec 'usb:3': expected ")));
    EXPECT_THAT(e.what(), EndsWith("\n3 problems in st.yaml"));
  }
}

TEST(Station, UnitLinkIsCheckedByTheLinkSpecParser) {
  // What hilt capture and the hardware rig accept, the station file accepts, and nothing else.
  EXPECT_EQ(error_of(replace(kMinimalTcp, "tcp:127.0.0.1:4001",
                             "serial:/dev/ttyUSB0?baud=921600&parity=even&stop=2&flow=hardware")),
            "");
  EXPECT_EQ(error_of(replace(kMinimalTcp, "tcp:127.0.0.1:4001", "sim")), "");
  EXPECT_THAT(
      error_of(replace(kMinimalTcp, "tcp:127.0.0.1:4001", "serial:/dev/ttyUSB0?baud=12345")),
      HasSubstr("st.yaml:7:9: unit.link: bad link spec 'serial:/dev/ttyUSB0?baud=12345': "
                "baud '12345' is not one of 9600"));
  EXPECT_THAT(error_of(replace(kMinimalTcp, "tcp:127.0.0.1:4001", "tcp:127.0.0.1:4001?retry=2")),
              HasSubstr("unknown tcp setting 'retry'"));
  EXPECT_THAT(error_of(replace(kMinimalTcp, "tcp:127.0.0.1:4001", "tcp:127.0.0.1:0")),
              HasSubstr("port '0' is not a number in 1..65535"));
}

TEST(Station, MapErrorsNameTheField) {
  EXPECT_THAT(error_of(replace(kMinimalTcp, "  port: 1502\n", "  port: 1502\n  map: TT-MB-9\n")),
              HasSubstr("turntable.map must be TT-MB-1 or a mapping, not 'TT-MB-9'"));
  EXPECT_THAT(error_of(replace(kMinimalTcp, "  port: 1502\n",
                               "  port: 1502\n  map:\n    base: TT-MB-1\n    word_order: ADBC\n")),
              HasSubstr("st.yaml:8:17: turntable.map.word_order must be ABCD, CDAB, BADC or DCBA, "
                        "not 'ADBC'"));
  EXPECT_THAT(error_of(replace(kMinimalTcp, "  port: 1502\n",
                               "  port: 1502\n  map:\n    base: TT-MB-1\n    axes:\n      outer:\n"
                               "        actual_rate: {address: 111, type: f32}\n")),
              HasSubstr("turntable.map: axes.outer.actual_rate: register 111 overlaps "
                        "axes.outer.actual_position"));
  EXPECT_THAT(
      error_of(replace(kMinimalTcp, "  port: 1502\n",
                       "  port: 1502\n  map:\n    base: TT-MB-1\n    axes:\n      outer:\n"
                       "        actual_rate: {address: 112, type: f16}\n")),
      HasSubstr("turntable.map.axes.outer.actual_rate.type must be u16, i16, u32, i32 or f32, "
                "not 'f16'"));
  // A map without base must be complete.
  EXPECT_THAT(
      error_of(replace(kMinimalTcp, "  port: 1502\n", "  port: 1502\n  map:\n    name: X\n")),
      HasSubstr("turntable.map needs the field 'word_order'"));
}

TEST(Station, UnreadableFileIsAnInputErrorNamingIt) {
  try {
    load_station("/nonexistent/station.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/station.yaml: cannot open station file"));
  }
}

}  // namespace
}  // namespace hilt::station
