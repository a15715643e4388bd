#pragma once
// RAII owners of libmodbus handles and error texts (internal to turntable/: libmodbus stays here).
#include <modbus/modbus.h>

#include <memory>
#include <string>

namespace hilt::turntable {

struct ModbusContextDeleter {
  void operator()(modbus_t* ctx) const noexcept {
    modbus_close(ctx);
    modbus_free(ctx);
  }
};
using ModbusContext = std::unique_ptr<modbus_t, ModbusContextDeleter>;

struct ModbusMappingDeleter {
  void operator()(modbus_mapping_t* mapping) const noexcept { modbus_mapping_free(mapping); }
};
using ModbusMapping = std::unique_ptr<modbus_mapping_t, ModbusMappingDeleter>;

// 1..11 for a Modbus exception answered by the server, else 0.
inline int modbus_exception_code(int errnum) noexcept {
  const int code = errnum - MODBUS_ENOBASE;
  return code >= MODBUS_EXCEPTION_ILLEGAL_FUNCTION && code < MODBUS_EXCEPTION_MAX ? code : 0;
}

// "illegal data value" for exceptions (the ICD's words), libmodbus' text otherwise.
inline std::string modbus_error_text(int errnum) {
  switch (modbus_exception_code(errnum)) {
    case MODBUS_EXCEPTION_ILLEGAL_FUNCTION:
      return "illegal function (Modbus exception 1)";
    case MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS:
      return "illegal data address (Modbus exception 2)";
    case MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE:
      return "illegal data value (Modbus exception 3)";
    case MODBUS_EXCEPTION_SLAVE_OR_SERVER_FAILURE:
      return "server device failure (Modbus exception 4)";
    case MODBUS_EXCEPTION_ACKNOWLEDGE:
      return "acknowledge (Modbus exception 5)";
    case MODBUS_EXCEPTION_SLAVE_OR_SERVER_BUSY:
      return "server device busy (Modbus exception 6)";
    default:
      return modbus_strerror(errnum);
  }
}

}  // namespace hilt::turntable
