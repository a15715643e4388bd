#pragma once
// A Modbus request that failed: the register it addressed, libmodbus' errno and, when the server
// answered with an exception, its code. No libmodbus here.
#include <string>

#include "core/error.hpp"

namespace hilt::modbus {

class ModbusError : public Error {
 public:
  ModbusError(const std::string& message, int address, int errnum, int exception_code)
      : Error(message), address_(address), errnum_(errnum), exception_code_(exception_code) {}
  int address() const noexcept { return address_; }
  int errnum() const noexcept { return errnum_; }
  // 1..11 when the server answered a Modbus exception, 0 for link errors (timeout, reset...).
  int exception_code() const noexcept { return exception_code_; }

 private:
  int address_;
  int errnum_;
  int exception_code_;
};

}  // namespace hilt::modbus
