#include "rins_io/link_spec.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "rins_io/rins_mb1.hpp"

namespace hilt::rins_io {
namespace {

std::string error_of(const std::string& spec) {
  try {
    parse_link_spec(spec);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(LinkSpec, SerialWithEverySetting) {
  const LinkSpec spec =
      parse_link_spec("serial:/dev/ttyUSB0?baud=921600&parity=even&stop=2&flow=hardware");
  const auto& s = std::get<SerialSettings>(spec);
  EXPECT_EQ(s.device, "/dev/ttyUSB0");
  EXPECT_EQ(s.baud, 921600u);
  EXPECT_EQ(s.parity, Parity::kEven);
  EXPECT_EQ(s.stop_bits, StopBits::kTwo);
  EXPECT_EQ(s.flow, FlowControl::kHardware);
  EXPECT_EQ(to_string(spec), "serial:/dev/ttyUSB0?baud=921600&parity=even&stop=2&flow=hardware");
  EXPECT_EQ(parse_link_spec(to_string(spec)), spec);
}

TEST(LinkSpec, SerialDefaultsAreTheIcds) {
  const auto s = std::get<SerialSettings>(parse_link_spec("serial:/dev/pts/3"));
  EXPECT_EQ(s.baud, 460800u);
  EXPECT_EQ(s.parity, Parity::kNone);
  EXPECT_EQ(s.stop_bits, StopBits::kOne);
  EXPECT_EQ(s.flow, FlowControl::kNone);
  EXPECT_EQ(to_string(LinkSpec{s}), "serial:/dev/pts/3?baud=460800&parity=none&stop=1&flow=none");
}

TEST(LinkSpec, Tcp) {
  const auto t = std::get<TcpSettings>(parse_link_spec("tcp:192.168.1.20:4001?reconnect=2.5"));
  EXPECT_EQ(t.host, "192.168.1.20");
  EXPECT_EQ(t.port, 4001);
  EXPECT_DOUBLE_EQ(t.reconnect_s, 2.5);
  const auto v6 = std::get<TcpSettings>(parse_link_spec("tcp:[::1]:5000"));
  EXPECT_EQ(v6.host, "::1");
  EXPECT_EQ(v6.port, 5000);
  EXPECT_EQ(to_string(LinkSpec{v6}), "tcp:[::1]:5000?reconnect=5&connect_timeout=3");
  EXPECT_EQ(std::get<TcpSettings>(parse_link_spec("tcp:localhost:1?reconnect=0")).reconnect_s, 0);
}

TEST(LinkSpec, BadSpecsSayWhatIsWrong) {
  EXPECT_EQ(error_of("/dev/ttyUSB0"),
            "bad link spec '/dev/ttyUSB0': expected "
            "serial:DEVICE[?baud=460800&parity=none&stop=1&flow=none], tcp:HOST:PORT, "
            "modbus-tcp:HOST:PORT?unit=1 or modbus-rtu:DEVICE?baud=460800&unit=1");
  EXPECT_EQ(error_of("serial:"),
            "bad link spec 'serial:': no device (expected serial:/dev/ttyUSB0?baud=460800)");
  EXPECT_EQ(error_of("serial:/dev/ttyS0?baud=12345"),
            "bad link spec 'serial:/dev/ttyS0?baud=12345': baud '12345' is not one of 9600, "
            "19200, 38400, 57600, 115200, 230400, 460800, 500000, 576000, 921600, 1000000");
  EXPECT_EQ(
      error_of("serial:/dev/ttyS0?parity=mark"),
      "bad link spec 'serial:/dev/ttyS0?parity=mark': parity 'mark' is not none, odd or even");
  EXPECT_EQ(error_of("serial:/dev/ttyS0?stop=1.5"),
            "bad link spec 'serial:/dev/ttyS0?stop=1.5': stop '1.5' is not 1 or 2");
  EXPECT_EQ(error_of("serial:/dev/ttyS0?flow=maybe"),
            "bad link spec 'serial:/dev/ttyS0?flow=maybe': flow 'maybe' is not none, hardware or "
            "software");
  EXPECT_EQ(error_of("serial:/dev/ttyS0?speed=9600"),
            "bad link spec 'serial:/dev/ttyS0?speed=9600': unknown serial setting 'speed' (baud, "
            "parity, stop, flow, reconnect)");
  EXPECT_EQ(error_of("serial:/dev/ttyS0?baud"),
            "bad link spec 'serial:/dev/ttyS0?baud': expected KEY=VALUE, got 'baud'");
  EXPECT_EQ(error_of("serial:/dev/ttyS0?baud=9600&baud=9600"),
            "bad link spec 'serial:/dev/ttyS0?baud=9600&baud=9600': 'baud' given twice");
  EXPECT_EQ(error_of("tcp:host"), "bad link spec 'tcp:host': expected tcp:HOST:PORT");
  EXPECT_EQ(error_of("tcp::4001"), "bad link spec 'tcp::4001': no host (expected tcp:HOST:PORT)");
  EXPECT_EQ(error_of("tcp:host:70000"),
            "bad link spec 'tcp:host:70000': port '70000' is not a number in 1..65535");
  EXPECT_EQ(error_of("tcp:host:0"),
            "bad link spec 'tcp:host:0': port '0' is not a number in 1..65535");
  EXPECT_EQ(error_of("tcp:host:40x"),
            "bad link spec 'tcp:host:40x': port '40x' is not a number in 1..65535");
  EXPECT_EQ(error_of("tcp:host:4001?reconnect=-1"),
            "bad link spec 'tcp:host:4001?reconnect=-1': reconnect '-1' is not a number of "
            "seconds >= 0");
  EXPECT_EQ(error_of("tcp:host:4001?retry=1"),
            "bad link spec 'tcp:host:4001?retry=1': unknown tcp setting 'retry' (reconnect, "
            "connect_timeout)");
}

}  // namespace
}  // namespace hilt::rins_io

namespace hilt::rins_io {
namespace {

// Found by tests/fuzz/link_spec_fuzz: a host with ':' or brackets outside [...], or brackets
// around something that is no IPv6 address, named no host, and its canonical text did not parse
// back.
TEST(LinkSpec, AHostWithAColonOutsideBracketsIsRefused) {
  EXPECT_EQ(error_of("tcp:1]7cp:127..0.1:4001"),
            "bad link spec 'tcp:1]7cp:127..0.1:4001': host '1]7cp:127..0.1' is not a name or an "
            "IPv4 address (an IPv6 address goes in brackets: tcp:[ADDRESS]:PORT)");
  EXPECT_THAT(error_of("modbus-tcp:::1:502"), ::testing::HasSubstr("goes in brackets"));
  EXPECT_EQ(std::get<ModbusSettings>(parse_link_spec("modbus-tcp:[::1]:502")).endpoint.host, "::1");
  EXPECT_EQ(error_of("modbus-tcp:[8[]"),
            "bad link spec 'modbus-tcp:[8[]': '8[' in brackets is not an IPv6 address");
  EXPECT_THAT(error_of("tcp:[localhost]:4001"), ::testing::HasSubstr("not an IPv6 address"));
}

TEST(LinkSpec, ModbusTcpWithTheIcdDefaults) {
  const auto m = std::get<ModbusSettings>(parse_link_spec("modbus-tcp:10.0.0.5"));
  EXPECT_EQ(m.endpoint.transport, modbus::Transport::kTcp);
  EXPECT_EQ(m.endpoint.host, "10.0.0.5");
  EXPECT_EQ(m.endpoint.port, 502);
  EXPECT_EQ(m.unit_id, 1);
  EXPECT_EQ(to_string(LinkSpec{m}), "modbus-tcp:10.0.0.5:502?unit=1&timeout=0.05");
  const auto n = std::get<ModbusSettings>(
      parse_link_spec("modbus-tcp:127.0.0.1:1502?unit=7&timeout=0.2&imu=on"));
  EXPECT_EQ(n.endpoint.port, 1502);
  EXPECT_EQ(n.unit_id, 7);
  EXPECT_DOUBLE_EQ(n.timeout_s, 0.2);
  EXPECT_EQ(n.imu, std::optional<bool>(true));
  EXPECT_EQ(parse_link_spec(to_string(LinkSpec{n})), LinkSpec{n});
}

TEST(LinkSpec, ModbusRtuWithTheIcdDefaults) {
  const auto m = std::get<ModbusSettings>(parse_link_spec("modbus-rtu:/dev/ttyUSB0?unit=2"));
  EXPECT_EQ(m.endpoint.transport, modbus::Transport::kRtu);
  EXPECT_EQ(m.endpoint.device, "/dev/ttyUSB0");
  EXPECT_EQ(m.endpoint.baud, 460800);
  EXPECT_EQ(m.endpoint.parity, 'E');
  EXPECT_EQ(m.unit_id, 2);
  EXPECT_EQ(to_string(LinkSpec{m}),
            "modbus-rtu:/dev/ttyUSB0?baud=460800&parity=even&stop=1&unit=2&timeout=0.05");
  EXPECT_EQ(
      std::get<ModbusSettings>(parse_link_spec("modbus-rtu:/dev/x?baud=921600")).endpoint.baud,
      921600);
}

TEST(LinkSpec, ModbusRtuTooSlowFor200HzIsRefusedWithWhyAndWhatBaudWould) {
  // ICD RINS-MB-1, Throughput: 17 + 181 bytes of 11 bits at 230400 baud, plus 2 x 1.75 ms.
  EXPECT_EQ(error_of("modbus-rtu:/dev/ttyUSB0?baud=230400"),
            "bad link spec 'modbus-rtu:/dev/ttyUSB0?baud=230400': at 230400 baud a 2-record FC 23 "
            "poll takes 12.95 ms (17 + 181 bytes of 11 bits, plus 2 x 1.75 ms of silence): at "
            "most 154 records/s, less than the unit's 200 Hz NAV (ICD RINS-MB-1, Throughput); use "
            "baud=460800 (243 records/s)");
  EXPECT_THAT(error_of("modbus-rtu:/dev/ttyUSB0?baud=115200"),
              ::testing::HasSubstr("use baud=460800"));
}

TEST(LinkSpec, TheRtuBudgetIsTheIcds) {
  const mb1::RtuBudget b = mb1::rtu_budget(460800, 11, mb1::kNavRecord);
  EXPECT_EQ(b.request_bytes, 17);
  EXPECT_EQ(b.response_bytes, 181);
  EXPECT_NEAR(b.poll_s - 3.5e-3, 4.73e-3, 0.01e-3);  // "about 4.7 ms on the wire"
  EXPECT_NEAR(b.records_per_s, 243, 1);              // "about 120 polls/s: 240 records/s"
  EXPECT_NEAR(mb1::rtu_budget(230400, 11, mb1::kNavRecord).records_per_s, 154, 1);  // "150"
  // NAV followed by IMU (68 registers, 1 per window) cannot carry 200 Hz on any RTU baud rate.
  EXPECT_THAT(mb1::rtu_budget_problem(921600, 11, mb1::kNavImuRecord, 200),
              ::testing::HasSubstr("use Modbus TCP, or NAV records only (imu=off)"));
}

TEST(LinkSpec, BadModbusSpecsSayWhatIsWrong) {
  EXPECT_EQ(error_of("modbus-tcp:"),
            "bad link spec 'modbus-tcp:': no host (expected modbus-tcp:HOST[:PORT])");
  EXPECT_EQ(error_of("modbus-tcp:host:0"),
            "bad link spec 'modbus-tcp:host:0': port '0' is not a number in 1..65535");
  EXPECT_EQ(error_of("modbus-tcp:host?unit=0"),
            "bad link spec 'modbus-tcp:host?unit=0': unit '0' is not a Modbus unit id in 1..247");
  EXPECT_EQ(error_of("modbus-tcp:host?baud=9600"),
            "bad link spec 'modbus-tcp:host?baud=9600': unknown modbus-tcp setting 'baud' (unit, "
            "timeout, imu)");
  EXPECT_EQ(error_of("modbus-rtu:?baud=460800"),
            "bad link spec 'modbus-rtu:?baud=460800': no device (expected "
            "modbus-rtu:/dev/ttyUSB0?baud=460800&unit=1)");
  EXPECT_EQ(
      error_of("modbus-rtu:/dev/x?parity=mark"),
      "bad link spec 'modbus-rtu:/dev/x?parity=mark': parity 'mark' is not none, odd or even");
  EXPECT_EQ(error_of("modbus-rtu:/dev/x?imu=yes"),
            "bad link spec 'modbus-rtu:/dev/x?imu=yes': imu 'yes' is not on or off");
  EXPECT_EQ(error_of("modbus-rtu:/dev/x?timeout=0"),
            "bad link spec 'modbus-rtu:/dev/x?timeout=0': timeout '0' is not seconds in 0.001..10");
}

}  // namespace
}  // namespace hilt::rins_io
