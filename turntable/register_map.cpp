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
  return it != map.fault_names.end() ? it->second : "";
}

namespace {

struct Span {
  std::string name;
  int first;
  int count;
};

// The map's register spans, and the first problem found with them, in the order checked.
class AddressCheck {
 public:
  void problem(std::string text) {
    if (first_problem_.empty()) first_problem_ = std::move(text);
  }

  void single(const std::string& name, int address, bool required) {
    if (address < 0) {
      if (required) problem(name + ": register address required");
      return;
    }
    if (address > 65535)
      return problem(name + ": register address " + std::to_string(address) + " > 65535");
    spans_.push_back({name, address, 1});
  }

  void value(const std::string& name, const ValueRegister& reg) {
    if (reg.address < 0) return problem(name + ": register address required");
    if (reg.address + register_count(reg.type) - 1 > 65535)
      return problem(name + ": register address " + std::to_string(reg.address) + " out of range");
    if (reg.type != RegisterType::kF32 && !(reg.scale > 0 || reg.scale < 0))
      return problem(name + ": scale must be non-zero");
    spans_.push_back({name, reg.address, register_count(reg.type)});
  }

  // The first problem, else the first two spans that overlap, else "".
  std::string result() const {
    if (!first_problem_.empty()) return first_problem_;
    for (std::size_t i = 0; i < spans_.size(); ++i)
      for (std::size_t j = 0; j < i; ++j) {
        const Span& a = spans_[i];
        const Span& b = spans_[j];
        if (a.first < b.first + b.count && b.first < a.first + a.count)
          return a.name + ": register " + std::to_string(a.first) + " overlaps " + b.name;
      }
    return "";
  }

 private:
  std::vector<Span> spans_;
  std::string first_problem_;
};

std::string check_addresses(const RegisterMap& map) {
  AddressCheck check;
  check.single("registers.status", map.status_address, true);
  check.single("registers.fault_code", map.fault_code_address, true);
  check.single("registers.heartbeat", map.heartbeat_address, true);
  check.single("registers.command", map.command_address, true);
  check.single("registers.axis_count", map.axis_count_address, false);
  check.single("registers.firmware_version", map.firmware_address, false);
  for (int k = 0; k < kAxisCount; ++k) {
    const AxisMap& a = map.axes[static_cast<std::size_t>(k)];
    const std::string p = std::string("axes.") + axis_name(static_cast<Axis>(k)) + ".";
    if (a.sign != 1 && a.sign != -1) check.problem(p + "sign: must be 1 or -1");
    check.single(p + "mode", a.mode_address, true);
    check.value(p + "target_position", a.target_position);
    check.value(p + "target_rate", a.target_rate);
    check.value(p + "max_rate", a.max_rate);
    check.value(p + "accel", a.accel);
    check.value(p + "actual_position", a.actual_position);
    check.value(p + "actual_rate", a.actual_rate);
    check.single(p + "status", a.status_address, true);
  }
  return check.result();
}

using NamedValues = std::vector<std::pair<const char*, int>>;

// Bit numbers 0..15, or -1 where the controller has no such bit.
std::string check_bits(const NamedValues& bits) {
  for (const auto& [name, bit] : bits)
    if (bit != -1 && (bit < 0 || bit >= 16))
      return std::string(name) + ": bit must be 0..15 (or -1: none)";
  return "";
}

std::string check_status_bits(const RegisterMap& map) {
  const StatusBits& s = map.status_bits;
  const AxisStatusBits& x = map.axis_status_bits;
  std::string problem = check_bits({{"status_bits.ready", s.ready},
                                    {"status_bits.all_in_position", s.all_in_position},
                                    {"status_bits.any_moving", s.any_moving},
                                    {"status_bits.fault", s.fault},
                                    {"status_bits.emergency_stop", s.emergency_stop},
                                    {"status_bits.remote_enabled", s.remote_enabled}});
  if (problem.empty())
    problem = check_bits({{"axis_status_bits.in_position", x.in_position},
                          {"axis_status_bits.moving", x.moving},
                          {"axis_status_bits.limit", x.limit},
                          {"axis_status_bits.fault", x.fault}});
  if (problem.empty() && x.in_position < 0) problem = "axis_status_bits.in_position: required";
  return problem;
}

// Command codes 0..65535, all different; position and rate modes different.
std::string check_codes(const RegisterMap& map) {
  const CommandCodes& c = map.commands;
  const NamedValues codes = {{"commands.enable", c.enable},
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
  return "";
}

}  // namespace

std::string validate(const RegisterMap& map) {
  for (auto* check : {check_addresses, check_status_bits, check_codes})
    if (std::string problem = check(map); !problem.empty()) return problem;
  if (!(map.heartbeat_period_s > 0 && map.heartbeat_period_s <= 0.2))
    return "heartbeat_period_ms: must be in (0, 200] ms";
  return "";
}

}  // namespace hilt::turntable
