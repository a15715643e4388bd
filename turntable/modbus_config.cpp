#include "turntable/modbus_config.hpp"

#include <fmt/format.h>

namespace hilt::turntable {

std::string describe(const ModbusEndpoint& e, int unit_id) {
  if (e.transport == ModbusTransport::kTcp)
    return fmt::format("Modbus TCP {}:{} unit {}", e.host, e.port, unit_id);
  return fmt::format("Modbus RTU {} {} {}{}{} unit {}", e.device, e.baud, e.data_bits, e.parity,
                     e.stop_bits, unit_id);
}

}  // namespace hilt::turntable
