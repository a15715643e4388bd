#pragma once
// Link specs: one string names a link and its settings (docs/rins-link.md).
//   serial:DEVICE[?baud=460800&parity=none|odd|even&stop=1|2&flow=none|hardware|software
//                 &reconnect=SECONDS]                (re-open the same path after a loss; 0 = off)
//   tcp:HOST:PORT[?reconnect=SECONDS]      (a serial device server in raw mode; reconnect 0 = off)
//   modbus-tcp:HOST[:PORT][?unit=1&timeout=0.05&imu=on|off]              (RINS-MB-1, port 502)
//   modbus-rtu:DEVICE[?baud=460800&parity=even&stop=1&unit=1&timeout=0.05&imu=on|off]
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "modbus/endpoint.hpp"
#include "rins_io/link.hpp"

namespace hilt::rins_io {

enum class Parity { kNone, kOdd, kEven };
enum class StopBits { kOne, kTwo };
enum class FlowControl { kNone, kHardware, kSoftware };

struct SerialSettings {
  std::string device;
  unsigned baud = 460800;  // ICD default; 230400 and 921600 also valid
  Parity parity = Parity::kNone;
  StopBits stop_bits = StopBits::kOne;
  FlowControl flow = FlowControl::kNone;
  // After the device is lost (unplugged adapter), re-open the same path for this long; a
  // /dev/serial/by-id/ path finds a replugged adapter under its new ttyUSBn name.
  double reconnect_s = 5.0;
  bool operator==(const SerialSettings&) const = default;
};

struct TcpSettings {
  std::string host;
  std::uint16_t port = 0;
  double reconnect_s = 5.0;        // how long to keep reconnecting after the peer is lost
  double connect_timeout_s = 3.0;  // per connection attempt
  bool operator==(const TcpSettings&) const = default;
};

// The ICD RINS-MB-1 defaults: TCP port 502; RTU 460800 baud 8E1.
inline modbus::Endpoint rins_mb1_endpoint() {
  modbus::Endpoint e;
  e.port = 502;
  e.baud = 460800;
  e.parity = 'E';
  return e;
}

// A RINS-MB-1 unit polled over Modbus TCP or RTU (modbus_unit_link.hpp).
struct ModbusSettings {
  modbus::Endpoint endpoint = rins_mb1_endpoint();
  int unit_id = 1;
  double timeout_s = 0.05;  // response timeout of one poll (a 460800 RTU poll takes 8 ms)
  std::optional<bool> imu;  // write register 310 at open (IMU records on/off); none: leave it
  bool operator==(const ModbusSettings&) const = default;
};

using LinkSpec = std::variant<SerialSettings, TcpSettings, ModbusSettings>;

// Throws InputError naming the spec and what is wrong with it; a modbus-rtu baud rate too slow
// for 200 Hz NAV is refused here (ICD RINS-MB-1, Throughput), before anything moves.
LinkSpec parse_link_spec(std::string_view spec);
// Bits on the wire per byte of a Modbus RTU link: start, data, parity, stop (11 for 8E1).
int modbus_bits_per_byte(const modbus::Endpoint& endpoint) noexcept;

// The canonical spec string, with every setting spelled out.
std::string to_string(const LinkSpec& spec);

// Opens the link (serial port or TCP connection); throws LinkError when it cannot
// ("cannot open /dev/ttyUSB9: No such file or directory").
std::unique_ptr<Link> open_link(const LinkSpec& spec);

}  // namespace hilt::rins_io
