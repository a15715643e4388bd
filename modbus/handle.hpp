#pragma once
// RAII owners of libmodbus handles and the error texts every Modbus user of hilt prints (the
// turntable client, the unit link, the simulated servers).
#include <modbus/modbus.h>

#include <memory>
#include <string>

namespace hilt::modbus {

struct ContextDeleter {
  void operator()(modbus_t* ctx) const noexcept {
    modbus_close(ctx);
    modbus_free(ctx);
  }
};
using Context = std::unique_ptr<modbus_t, ContextDeleter>;

struct MappingDeleter {
  void operator()(modbus_mapping_t* mapping) const noexcept { modbus_mapping_free(mapping); }
};
using Mapping = std::unique_ptr<modbus_mapping_t, MappingDeleter>;

// 1..11 for a Modbus exception answered by the server, else 0.
inline int exception_code(int errnum) noexcept {
  const int code = errnum - MODBUS_ENOBASE;
  return code >= MODBUS_EXCEPTION_ILLEGAL_FUNCTION && code < MODBUS_EXCEPTION_MAX ? code : 0;
}

// "illegal data value (Modbus exception 3)" for exceptions, libmodbus' text otherwise.
inline std::string error_text(int errnum) {
  switch (exception_code(errnum)) {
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

}  // namespace hilt::modbus
