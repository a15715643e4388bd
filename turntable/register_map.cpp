#include "turntable/register_map.hpp"

#include <set>
#include <utility>
#include <vector>

namespace hilt::turntable {

int register_count(RegisterType type) noexcept {
  return type == RegisterType::kU16 || type == RegisterType::kI16 ? 1 : 2;
}

const char* to_string(RegisterType type) noexcept {
  switch (type) {
    case RegisterType::kU16:
      return "u16";
    case RegisterType::kI16:
      return "i16";
    case RegisterType::kU32:
      return "u32";
    case RegisterType::kI32:
      return "i32";
    case RegisterType::kF32:
      return "f32";
  }
  return "?";
}

const char* to_string(WordOrder order) noexcept {
  switch (order) {
    case WordOrder::kABCD:
      return "ABCD";
    case WordOrder::kCDAB:
      return "CDAB";
    case WordOrder::kBADC:
      return "BADC";
    case WordOrder::kDCBA:
      return "DCBA";
  }
  return "?";
}

const char* axis_name(Axis axis) noexcept {
  switch (axis) {
    case Axis::kOuter:
      return "outer";
    case Axis::kMiddle:
      return "middle";
    case Axis::kInner:
      return "inner";
  }
  return "?";
}

RegisterMap tt_mb_1_map() {
  RegisterMap map;
  for (int k = 0; k < kAxisCount; ++k) {
    const int base = 100 + 20 * k;
    AxisMap& a = map.axes[static_cast<std::size_t>(k)];
    a.mode_address = base;
    a.target_position = {base + 2, RegisterType::kF32, 1.0};
    a.target_rate = {base + 4, RegisterType::kF32, 1.0};
    a.max_rate = {base + 6, RegisterType::kF32, 1.0};
    a.accel = {base + 8, RegisterType::kF32, 1.0};
    a.actual_position = {base + 10, RegisterType::kF32, 1.0};
    a.actual_rate = {base + 12, RegisterType::kF32, 1.0};
    a.status_address = base + 14;
  }
  map.fault_names = {
      {0, "none"},       {1, "axis following error"}, {2, "axis limit"},      {3, "emergency stop"},
      {4, "over-speed"}, {5, "amplifier fault"},      {7, "watchdog expired"}};
  return map;
}

std::string fault_name(const RegisterMap& map, int code) {
  const auto it = map.fault_names.find(code);
  if (it != map.fault_names.end()) return it->second;
  return "fault code " + std::to_string(code);
}

namespace {
struct Span {
  std::string name;
  int first;
  int count;
};
}  // namespace

std::string validate(const RegisterMap& map) {
  std::vector<Span> spans;
  auto add_single = [&](const std::string& name, int address, bool required) -> std::string {
    if (address < 0) return required ? name + ": register address required" : "";
    if (address > 65535) return name + ": register address " + std::to_string(address) + " > 65535";
    spans.push_back({name, address, 1});
    return "";
  };
  auto add_value = [&](const std::string& name, const ValueRegister& reg) -> std::string {
    if (reg.address < 0) return name + ": register address required";
    if (reg.address + register_count(reg.type) - 1 > 65535)
      return name + ": register address " + std::to_string(reg.address) + " out of range";
    if (reg.type != RegisterType::kF32 && !(reg.scale > 0 || reg.scale < 0))
      return name + ": scale must be non-zero";
    spans.push_back({name, reg.address, register_count(reg.type)});
    return "";
  };
  std::vector<std::string> errors;
  auto note = [&](std::string e) {
    if (!e.empty()) errors.push_back(std::move(e));
  };
  note(add_single("registers.status", map.status_address, true));
  note(add_single("registers.fault_code", map.fault_code_address, true));
  note(add_single("registers.heartbeat", map.heartbeat_address, true));
  note(add_single("registers.command", map.command_address, true));
  note(add_single("registers.axis_count", map.axis_count_address, false));
  note(add_single("registers.firmware_version", map.firmware_address, false));
  for (int k = 0; k < kAxisCount; ++k) {
    const AxisMap& a = map.axes[static_cast<std::size_t>(k)];
    const std::string p = std::string("axes.") + axis_name(static_cast<Axis>(k)) + ".";
    if (a.sign != 1 && a.sign != -1) note(p + "sign: must be 1 or -1");
    note(add_single(p + "mode", a.mode_address, true));
    note(add_value(p + "target_position", a.target_position));
    note(add_value(p + "target_rate", a.target_rate));
    note(add_value(p + "max_rate", a.max_rate));
    note(add_value(p + "accel", a.accel));
    note(add_value(p + "actual_position", a.actual_position));
    note(add_value(p + "actual_rate", a.actual_rate));
    note(add_single(p + "status", a.status_address, true));
  }
  if (!errors.empty()) return errors.front();
  for (std::size_t i = 0; i < spans.size(); ++i)
    for (std::size_t j = 0; j < i; ++j) {
      const Span& a = spans[i];
      const Span& b = spans[j];
      if (a.first < b.first + b.count && b.first < a.first + a.count)
        return a.name + ": register " + std::to_string(a.first) + " overlaps " + b.name;
    }
  auto bit_ok = [](int bit, bool optional) {
    return (optional && bit == -1) || (bit >= 0 && bit < 16);
  };
  const StatusBits& s = map.status_bits;
  const std::vector<std::pair<const char*, int>> status_bits = {
      {"status_bits.ready", s.ready},
      {"status_bits.all_in_position", s.all_in_position},
      {"status_bits.any_moving", s.any_moving},
      {"status_bits.fault", s.fault},
      {"status_bits.emergency_stop", s.emergency_stop},
      {"status_bits.remote_enabled", s.remote_enabled}};
  for (const auto& [name, bit] : status_bits)
    if (!bit_ok(bit, true)) return std::string(name) + ": bit must be 0..15 (or -1: none)";
  const AxisStatusBits& x = map.axis_status_bits;
  const std::vector<std::pair<const char*, int>> axis_bits = {
      {"axis_status_bits.in_position", x.in_position},
      {"axis_status_bits.moving", x.moving},
      {"axis_status_bits.limit", x.limit},
      {"axis_status_bits.fault", x.fault}};
  for (const auto& [name, bit] : axis_bits)
    if (!bit_ok(bit, true)) return std::string(name) + ": bit must be 0..15 (or -1: none)";
  if (x.in_position < 0) return "axis_status_bits.in_position: required";
  const CommandCodes& c = map.commands;
  const std::vector<std::pair<const char*, int>> codes = {{"commands.enable", c.enable},
                                                          {"commands.disable", c.disable},
                                                          {"commands.stop_all", c.stop_all},
                                                          {"commands.clear_fault", c.clear_fault},
                                                          {"commands.execute", c.execute}};
  std::set<int> seen;
  for (const auto& [name, code] : codes) {
    if (code < 0 || code > 65535) return std::string(name) + ": command code must be 0..65535";
    if (!seen.insert(code).second)
      return std::string(name) + ": command code " + std::to_string(code) + " used twice";
  }
  if (map.modes.position == map.modes.rate) return "modes: position and rate codes must differ";
  if (!(map.heartbeat_period_s > 0 && map.heartbeat_period_s <= 0.2))
    return "heartbeat_period_ms: must be in (0, 200] ms";
  return "";
}

}  // namespace hilt::turntable
