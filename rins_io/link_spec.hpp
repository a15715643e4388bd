#pragma once
// Link specs: one string names a link and its settings (docs/rins-link.md).
//   serial:DEVICE[?baud=460800&parity=none|odd|even&stop=1|2&flow=none|hardware|software]
//   tcp:HOST:PORT[?reconnect=SECONDS]      (a serial device server in raw mode; reconnect 0 = off)
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <variant>

#include "rins_io/link.hpp"

namespace hilt::rins {

enum class Parity { kNone, kOdd, kEven };
enum class StopBits { kOne, kTwo };
enum class FlowControl { kNone, kHardware, kSoftware };

struct SerialSettings {
  std::string device;
  unsigned baud = 460800;  // ICD default; 230400 and 921600 also valid
  Parity parity = Parity::kNone;
  StopBits stop_bits = StopBits::kOne;
  FlowControl flow = FlowControl::kNone;
  bool operator==(const SerialSettings&) const = default;
};

struct TcpSettings {
  std::string host;
  std::uint16_t port = 0;
  double reconnect_s = 5.0;        // how long to keep reconnecting after the peer is lost
  double connect_timeout_s = 3.0;  // per connection attempt
  bool operator==(const TcpSettings&) const = default;
};

using LinkSpec = std::variant<SerialSettings, TcpSettings>;

// Throws InputError naming the spec and what is wrong with it.
LinkSpec parse_link_spec(std::string_view spec);
// The canonical spec string, with every setting spelled out.
std::string to_string(const LinkSpec& spec);

// Opens the link (serial port or TCP connection); throws LinkError when it cannot
// ("cannot open /dev/ttyUSB9: No such file or directory").
std::unique_ptr<Link> open_link(const LinkSpec& spec);

}  // namespace hilt::rins
