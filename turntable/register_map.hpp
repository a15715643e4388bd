#pragma once
// A turntable maker's Modbus register map as plain data (hardware differences are
// data). TT-MB-1 (the customer's ICD turntable-modbus.md) is the built-in default; another maker's
// table is described by a station file (parsed in harness/station.cpp), not by a new class.
#include <array>
#include <map>
#include <string>

#include "turntable/turntable.hpp"

namespace hilt::turntable {

// How a value occupies registers: one 16-bit register (u16, i16) or two (u32, i32, f32).
enum class RegisterType { kU16, kI16, kU32, kI32, kF32 };
// Byte order of a 32-bit value over two registers, named as libmodbus names them: ABCD is the
// big-endian value with the high word in the lower address.
enum class WordOrder { kABCD, kCDAB, kBADC, kDCBA };

int register_count(RegisterType type) noexcept;  // 1 or 2
const char* to_string(RegisterType type) noexcept;
const char* to_string(WordOrder order) noexcept;

// Where a numeric quantity lives. Engineering value = raw * scale (scale is ignored for f32).
struct ValueRegister {
  int address = -1;
  RegisterType type = RegisterType::kF32;
  double scale = 1.0;
};

// One axis of the table, in TT-MB-1 geometry (outer, middle, inner). The map's axis entry says
// where the controller keeps it (any controller axis order) and how its angles relate to the
// geometric ones: register_angle = sign * geometric_angle + offset_deg (wrapped to the range).
struct AxisMap {
  int sign = 1;  // +1 or -1
  double offset_deg = 0;
  int mode_address = -1;
  ValueRegister target_position;
  ValueRegister target_rate;
  ValueRegister max_rate;
  ValueRegister accel;
  ValueRegister actual_position;
  ValueRegister actual_rate;
  int status_address = -1;
};

// Bit numbers (0..15) in the controller status register; -1 when the controller has no such bit.
struct StatusBits {
  int ready = 0;
  int all_in_position = 1;
  int any_moving = 2;
  int fault = 3;
  int emergency_stop = 4;
  int remote_enabled = 5;
};

struct AxisStatusBits {
  int in_position = 0;
  int moving = 1;
  int limit = 2;
  int fault = 3;
};

// Values written to the command register.
struct CommandCodes {
  int enable = 1;
  int disable = 2;
  int stop_all = 3;
  int clear_fault = 4;
  int execute = 5;
};

struct ModeCodes {
  int position = 0;
  int rate = 1;
};

// Range the controller uses for positions: [0, 360) or [-180, 180).
enum class PositionRange { k0To360, kPlusMinus180 };

struct RegisterMap {
  std::string name = "TT-MB-1";
  WordOrder word_order = WordOrder::kABCD;
  PositionRange position_range = PositionRange::k0To360;
  int status_address = 0;
  int fault_code_address = 1;
  int heartbeat_address = 2;
  int command_address = 3;
  int axis_count_address = 4;       // -1: not available
  int firmware_address = 5;         // -1: not available
  double heartbeat_period_s = 0.2;  // the host writes at least this often (TT-MB-1 needs <= 0.5 s)
  StatusBits status_bits;
  AxisStatusBits axis_status_bits;
  CommandCodes commands;
  ModeCodes modes;
  std::array<AxisMap, kAxisCount> axes{};  // indexed by Axis (outer, middle, inner)
  std::map<int, std::string> fault_names;  // fault code -> text
};

// The reference controller of ICD TT-MB-1 (turntable-modbus.md).
RegisterMap tt_mb_1_map();

// Checks addresses, bits, overlaps and codes; returns "" when valid, else a message naming the
// field (e.g. "axes.middle.actual_rate: register 132 overlaps axes.middle.actual_position").
std::string validate(const RegisterMap& map);

const char* axis_name(Axis axis) noexcept;  // "outer", "middle", "inner"
// The map's text for a fault code ("watchdog expired"), "" when the map does not name it.
std::string fault_name(const RegisterMap& map, int code);

}  // namespace hilt::turntable
