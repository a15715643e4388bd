#pragma once
// How to reach a Modbus turntable controller: plain data filled from a station file
// (harness/station.cpp); no libmodbus here.
#include <string>

#include "modbus/endpoint.hpp"
#include "turntable/limits.hpp"
#include "turntable/register_map.hpp"

namespace hilt::turntable {

// The endpoint is modbus/'s; TT-MB-1's RTU default is 19200 baud 8E1.
using ModbusTransport = modbus::Transport;
using ModbusEndpoint = modbus::Endpoint;

struct ModbusOptions {
  ModbusEndpoint endpoint;
  int unit_id = 1;
  double response_timeout_s = 0.5;
  int retries = 2;  // attempts after the first one; each preceded by flush/reconnect
  // Before enabling, the heartbeat register is watched this long for another host writing it:
  // longer than TT-MB-1's 500 ms heartbeat period (0: not watched).
  double foreign_master_watch_s = 0.6;
  RegisterMap map = tt_mb_1_map();
  StationLimits limits = tt_mb_1_limits();
};

using modbus::describe;

}  // namespace hilt::turntable
