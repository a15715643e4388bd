#pragma once
// How to reach a Modbus turntable controller: plain data filled from a station file
// (harness/station.cpp); no libmodbus here.
#include <string>

#include "turntable/limits.hpp"
#include "turntable/register_map.hpp"

namespace hilt::turntable {

enum class ModbusTransport { kTcp, kRtu };

struct ModbusEndpoint {
  ModbusTransport transport = ModbusTransport::kTcp;
  std::string host = "127.0.0.1";  // TCP
  int port = 502;                  // TCP
  std::string device;              // RTU, e.g. /dev/ttyUSB0
  int baud = 19200;                // RTU (TT-MB-1 default 19200 8E1)
  char parity = 'E';               // 'N', 'E' or 'O'
  int data_bits = 8;
  int stop_bits = 1;
};

struct ModbusOptions {
  ModbusEndpoint endpoint;
  int unit_id = 1;
  double response_timeout_s = 0.5;
  int retries = 2;  // attempts after the first one; each preceded by flush/reconnect
  RegisterMap map = tt_mb_1_map();
  StationLimits limits = tt_mb_1_limits();
};

// "Modbus TCP 127.0.0.1:1502 unit 1" / "Modbus RTU /dev/ttyUSB0 19200 8E1 unit 1".
std::string describe(const ModbusEndpoint& endpoint, int unit_id);

}  // namespace hilt::turntable
