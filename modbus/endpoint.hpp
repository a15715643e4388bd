#pragma once
// Where a Modbus server is: plain data (a station file or a link spec fills it); no libmodbus here.
#include <string>

namespace hilt::modbus {

enum class Transport { kTcp, kRtu };

struct Endpoint {
  Transport transport = Transport::kTcp;
  std::string host = "127.0.0.1";  // TCP
  int port = 502;                  // TCP
  std::string device;              // RTU, e.g. /dev/ttyUSB0
  int baud = 19200;                // RTU
  char parity = 'E';               // 'N', 'E' or 'O'
  int data_bits = 8;
  int stop_bits = 1;
  bool operator==(const Endpoint&) const = default;
};

// "Modbus TCP 127.0.0.1:1502 unit 1" / "Modbus RTU /dev/ttyUSB0 19200 8E1 unit 1".
std::string describe(const Endpoint& endpoint, int unit_id);

}  // namespace hilt::modbus
