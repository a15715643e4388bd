#include "harness/station/register_map_reader.hpp"

#include <fmt/format.h>

#include <array>
#include <initializer_list>
#include <vector>

namespace hilt::station {

using turntable::AxisMap;
using turntable::RegisterMap;
using turntable::RegisterType;
using turntable::ValueRegister;
using turntable::WordOrder;
using yaml_reader::Choice;
using yaml_reader::Need;
using yaml_reader::Range;
using yaml_reader::YamlReader;

namespace {

constexpr double kMaxAddress = 65535;
constexpr Range kAddress{0, kMaxAddress};
constexpr Range kOptionalAddress{-1, kMaxAddress};  // -1: the controller has no such register
constexpr Range kBit{-1, 15};                       // -1: the controller has no such bit
constexpr Range kCode{0, 65535};

constexpr std::array<Choice<RegisterType>, 5> kRegisterTypes = {{{"u16", RegisterType::kU16},
                                                                 {"i16", RegisterType::kI16},
                                                                 {"u32", RegisterType::kU32},
                                                                 {"i32", RegisterType::kI32},
                                                                 {"f32", RegisterType::kF32}}};
constexpr std::array<Choice<WordOrder>, 4> kWordOrders = {{{"ABCD", WordOrder::kABCD},
                                                           {"CDAB", WordOrder::kCDAB},
                                                           {"BADC", WordOrder::kBADC},
                                                           {"DCBA", WordOrder::kDCBA}}};
constexpr std::array<Choice<turntable::PositionRange>, 2> kPositionRanges = {
    {{"0_360", turntable::PositionRange::k0To360},
     {"pm180", turntable::PositionRange::kPlusMinus180}}};
constexpr std::array<Choice<bool>, 1> kBuiltInMaps = {{{"TT-MB-1", true}}};

// A section of whole numbers, e.g. status_bits: {ready: 0, fault: 3, ...}.
struct IntField {
  const char* key;
  int* out;
  bool needed = true;  // required in a map without base
};

void read_int_section(YamlReader& r, const YAML::Node& parent, const char* key,
                      const std::string& parent_path, Need need, const Range& range,
                      std::initializer_list<IntField> fields) {
  const YAML::Node node = r.field(parent, key, parent_path, need);
  if (!node) return;
  const std::string path = YamlReader::join(parent_path, key);
  std::vector<std::string> keys;
  for (const IntField& f : fields) keys.emplace_back(f.key);
  r.mapping(node, path, keys);
  for (const IntField& f : fields)
    r.read(node, f.key, path, *f.out, range, f.needed ? need : Need::kOptional);
}

ValueRegister read_value_register(YamlReader& r, const YAML::Node& node, const std::string& path,
                                  ValueRegister reg, Need need) {
  r.mapping(node, path, {"address", "type", "scale"});
  r.read(node, "address", path, reg.address, kAddress, need);
  r.read(node, "type", path, reg.type, kRegisterTypes, need);
  double scale = reg.scale;
  if (r.read(node, "scale", path, scale, {-1e9, 1e9})) {
    if (scale == 0)
      r.problem(node["scale"], path + ".scale must not be zero");
    else if (reg.type == RegisterType::kF32 && scale != 1.0)
      r.problem(node["scale"],
                path + ".scale must be 1 for an f32 register (it carries engineering values)");
    else
      reg.scale = scale;
  }
  return reg;
}

AxisMap read_axis_map(YamlReader& r, const YAML::Node& node, const std::string& path, AxisMap a,
                      Need need) {
  r.mapping(node, path,
            {"sign", "offset_deg", "mode", "target_position", "target_rate", "max_rate", "accel",
             "actual_position", "actual_rate", "status"});
  int sign = a.sign;
  if (r.read(node, "sign", path, sign, {-1, 1})) {
    if (sign == 0)
      r.problem(node["sign"], path + ".sign must be 1 or -1, not '0'");
    else
      a.sign = sign;
  }
  r.read(node, "offset_deg", path, a.offset_deg, {-360, 360, "deg"});
  r.read(node, "mode", path, a.mode_address, kAddress, need);
  r.read(node, "status", path, a.status_address, kAddress, need);
  const std::array<std::pair<const char*, ValueRegister AxisMap::*>, 6> values = {
      {{"target_position", &AxisMap::target_position},
       {"target_rate", &AxisMap::target_rate},
       {"max_rate", &AxisMap::max_rate},
       {"accel", &AxisMap::accel},
       {"actual_position", &AxisMap::actual_position},
       {"actual_rate", &AxisMap::actual_rate}}};
  for (const auto& [key, member] : values)
    if (const YAML::Node reg = r.field(node, key, path, need))
      a.*member = read_value_register(r, reg, YamlReader::join(path, key), a.*member, need);
  return a;
}

void read_axes(YamlReader& r, const YAML::Node& map_node, const std::string& map_path, Need need,
               RegisterMap& map) {
  const YAML::Node node = r.field(map_node, "axes", map_path, need);
  if (!node) return;
  const std::string path = YamlReader::join(map_path, "axes");
  r.mapping(node, path, {"outer", "middle", "inner"});
  for (int k = 0; k < turntable::kAxisCount; ++k) {
    const char* name = turntable::axis_name(static_cast<turntable::Axis>(k));
    auto& axis = map.axes[static_cast<std::size_t>(k)];
    if (const YAML::Node a = r.field(node, name, path, need))
      axis = read_axis_map(r, a, YamlReader::join(path, name), axis, need);
  }
}

void read_fault_codes(YamlReader& r, const YAML::Node& map_node, const std::string& map_path,
                      RegisterMap& map) {
  const YAML::Node node = r.field(map_node, "fault_codes", map_path, Need::kOptional);
  if (!node) return;
  const std::string path = YamlReader::join(map_path, "fault_codes");
  if (!node.IsMap()) {
    r.problem(node, path + " must be a mapping of fault code to text");
    return;
  }
  for (const auto& kv : node) {
    const std::optional<long long> code = r.whole_number(kv.first, path + " key", kCode);
    const std::optional<std::string> text =
        r.text(kv.second, YamlReader::join(path, kv.first.IsScalar() ? kv.first.Scalar() : "?"));
    if (code && text) map.fault_names[static_cast<int>(*code)] = *text;
  }
}

// name, word_order, position_range, heartbeat_period_ms.
void read_protocol(YamlReader& r, const YAML::Node& node, const std::string& path, Need need,
                   RegisterMap& map) {
  r.read(node, "name", path, map.name, need);
  r.read(node, "word_order", path, map.word_order, kWordOrders, need);
  r.read(node, "position_range", path, map.position_range, kPositionRanges);
  int heartbeat_ms = 0;
  if (r.read(node, "heartbeat_period_ms", path, heartbeat_ms, {10, 200, "ms"}))
    map.heartbeat_period_s = heartbeat_ms / 1000.0;
}

void read_controller_registers(YamlReader& r, const YAML::Node& node, const std::string& path,
                               Need need, RegisterMap& map) {
  read_int_section(r, node, "registers", path, need, kOptionalAddress,
                   {{"status", &map.status_address},
                    {"fault_code", &map.fault_code_address},
                    {"heartbeat", &map.heartbeat_address},
                    {"command", &map.command_address},
                    {"axis_count", &map.axis_count_address, false},
                    {"firmware_version", &map.firmware_address, false}});
  auto& sb = map.status_bits;
  read_int_section(r, node, "status_bits", path, need, kBit,
                   {{"ready", &sb.ready},
                    {"all_in_position", &sb.all_in_position},
                    {"any_moving", &sb.any_moving},
                    {"fault", &sb.fault},
                    {"emergency_stop", &sb.emergency_stop},
                    {"remote_enabled", &sb.remote_enabled}});
  auto& ab = map.axis_status_bits;
  read_int_section(r, node, "axis_status_bits", path, need, kBit,
                   {{"in_position", &ab.in_position},
                    {"moving", &ab.moving},
                    {"limit", &ab.limit},
                    {"fault", &ab.fault}});
  auto& c = map.commands;
  read_int_section(r, node, "commands", path, need, kCode,
                   {{"enable", &c.enable},
                    {"disable", &c.disable},
                    {"stop_all", &c.stop_all},
                    {"clear_fault", &c.clear_fault},
                    {"execute", &c.execute}});
  read_int_section(r, node, "modes", path, need, kCode,
                   {{"position", &map.modes.position}, {"rate", &map.modes.rate}});
}

}  // namespace

RegisterMap read_register_map(YamlReader& r, const YAML::Node& node, const std::string& path) {
  RegisterMap map = turntable::tt_mb_1_map();
  if (node.IsScalar()) {
    if (node.Scalar() != "TT-MB-1")
      r.problem(node,
                fmt::format("{} must be TT-MB-1 or a mapping, not '{}'", path, node.Scalar()));
    return map;
  }
  const std::size_t problems_before = r.problem_count();
  if (!r.mapping(
          node, path,
          {"base", "name", "word_order", "position_range", "heartbeat_period_ms", "registers",
           "status_bits", "axis_status_bits", "commands", "modes", "fault_codes", "axes"}))
    return map;
  bool based = false;  // on TT-MB-1: fields left out keep their TT-MB-1 values
  r.read(node, "base", path, based, kBuiltInMaps);
  const Need need = node["base"] ? Need::kOptional : Need::kRequired;
  if (!based) map.fault_names.clear();
  read_protocol(r, node, path, need, map);
  read_controller_registers(r, node, path, need, map);
  read_fault_codes(r, node, path, map);
  read_axes(r, node, path, need, map);
  // The map as a whole (overlaps, distinct codes) only when its fields are right.
  if (r.problem_count() == problems_before)
    if (const std::string problem = turntable::validate(map); !problem.empty())
      r.problem(node, fmt::format("{}: {}", path, problem));
  return map;
}

}  // namespace hilt::station
