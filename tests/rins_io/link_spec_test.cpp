#include "rins_io/link_spec.hpp"

#include <gtest/gtest.h>

#include <string>

namespace hilt::rins {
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
            "serial:DEVICE[?baud=460800&parity=none&stop=1&flow=none] or tcp:HOST:PORT");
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
            "parity, stop, flow)");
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
}  // namespace hilt::rins
