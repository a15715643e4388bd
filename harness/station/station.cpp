#include "harness/station/station.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <set>
#include <sstream>
#include <vector>

#include "core/error.hpp"
#include "core/sha256.hpp"

namespace hilt::harness {

using turntable::Axis;
using turntable::AxisMap;
using turntable::RegisterMap;
using turntable::RegisterType;
using turntable::ValueRegister;
using turntable::WordOrder;

const char* to_string(TurntableKind kind) noexcept {
  switch (kind) {
    case TurntableKind::kSimulated:
      return "simulated";
    case TurntableKind::kModbusTcp:
      return "modbus_tcp";
    case TurntableKind::kModbusRtu:
      return "modbus_rtu";
  }
  return "?";
}

namespace {

// Walks the YAML tree with the file name at hand, so every message is "FILE:LINE:COL: message".
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const YAML::Node& node, const std::string& message) const {
    const YAML::Mark mark = node.Mark();
    if (mark.is_null()) throw InputError(fmt::format("{}: {}", source_, message));
    throw InputError(fmt::format("{}:{}:{}: {}", source_, mark.line + 1, mark.column + 1, message));
  }

  // A mapping with only the allowed keys, each at most once.
  void expect_map(const YAML::Node& node, const std::string& path,
                  const std::vector<std::string>& allowed) const {
    if (!node.IsMap()) fail(node, fmt::format("{}: expected a mapping", path));
    std::set<std::string> seen;
    for (const auto& kv : node) {
      const std::string key = kv.first.Scalar();
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
        fail(kv.first, fmt::format("unknown key '{}' in {} (expected one of: {})", key, path,
                                   fmt::join(allowed, ", ")));
      if (!seen.insert(key).second)
        fail(kv.first, fmt::format("duplicate key '{}' in {}", key, path));
    }
  }

  YAML::Node required(const YAML::Node& map, const std::string& key,
                      const std::string& path) const {
    const YAML::Node node = map[key];
    if (!node) fail(map, fmt::format("missing field '{}'", join(path, key)));
    return node;
  }

  std::string string(const YAML::Node& node, const std::string& path) const {
    if (!node.IsScalar()) fail(node, fmt::format("{}: expected a string", path));
    return node.Scalar();
  }

  double number(const YAML::Node& node, const std::string& path, double lo, double hi) const {
    if (!node.IsScalar()) fail(node, fmt::format("{}: expected a number", path));
    double value = 0;
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(node, fmt::format("{}: expected a number, got '{}'", path, node.Scalar()));
    }
    if (!std::isfinite(value) || value < lo || value > hi)
      fail(node, fmt::format("{}: {} is out of range [{}, {}]", path, node.Scalar(), lo, hi));
    return value;
  }

  int integer(const YAML::Node& node, const std::string& path, int lo, int hi) const {
    if (!node.IsScalar()) fail(node, fmt::format("{}: expected an integer", path));
    long long value = 0;
    try {
      value = node.as<long long>();
    } catch (const YAML::Exception&) {
      fail(node, fmt::format("{}: expected an integer, got '{}'", path, node.Scalar()));
    }
    if (value < lo || value > hi)
      fail(node, fmt::format("{}: {} is out of range [{}, {}]", path, value, lo, hi));
    return static_cast<int>(value);
  }

  // Reads `key` into `out` when present; when absent, fails if `require`, else keeps `out`.
  template <class F>
  void field(const YAML::Node& map, const std::string& key, const std::string& path, bool require,
             F read) const {
    const YAML::Node node = map[key];
    if (!node) {
      if (require) fail(map, fmt::format("missing field '{}'", join(path, key)));
      return;
    }
    read(node, join(path, key));
  }

  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

 private:
  std::string source_;
};

constexpr int kMaxAddress = 65535;
constexpr double kMaxLimit = 10000.0;  // deg/s or deg/s^2: a typo guard, not a physical limit

ValueRegister read_value_register(const Reader& r, const YAML::Node& node, const std::string& path,
                                  ValueRegister reg, bool require) {
  r.expect_map(node, path, {"address", "type", "scale"});
  r.field(node, "address", path, require, [&](const YAML::Node& n, const std::string& p) {
    reg.address = r.integer(n, p, 0, kMaxAddress);
  });
  r.field(node, "type", path, require, [&](const YAML::Node& n, const std::string& p) {
    const std::string t = r.string(n, p);
    if (t == "u16")
      reg.type = RegisterType::kU16;
    else if (t == "i16")
      reg.type = RegisterType::kI16;
    else if (t == "u32")
      reg.type = RegisterType::kU32;
    else if (t == "i32")
      reg.type = RegisterType::kI32;
    else if (t == "f32")
      reg.type = RegisterType::kF32;
    else
      r.fail(n, fmt::format("{}: unknown register type '{}' (expected u16, i16, u32, i32 or f32)",
                            p, t));
  });
  r.field(node, "scale", path, false, [&](const YAML::Node& n, const std::string& p) {
    reg.scale = r.number(n, p, -1e9, 1e9);
    if (reg.scale == 0) r.fail(n, p + ": scale must not be zero");
  });
  if (reg.type == RegisterType::kF32 && node["scale"] && reg.scale != 1.0)
    r.fail(node["scale"], path + ".scale: f32 registers carry engineering values; scale must be 1");
  return reg;
}

AxisMap read_axis_map(const Reader& r, const YAML::Node& node, const std::string& path, AxisMap a,
                      bool require) {
  r.expect_map(node, path,
               {"sign", "offset_deg", "mode", "target_position", "target_rate", "max_rate", "accel",
                "actual_position", "actual_rate", "status"});
  r.field(node, "sign", path, false, [&](const YAML::Node& n, const std::string& p) {
    a.sign = r.integer(n, p, -1, 1);
    if (a.sign == 0) r.fail(n, p + ": sign must be 1 or -1");
  });
  r.field(node, "offset_deg", path, false, [&](const YAML::Node& n, const std::string& p) {
    a.offset_deg = r.number(n, p, -360, 360);
  });
  r.field(node, "mode", path, require, [&](const YAML::Node& n, const std::string& p) {
    a.mode_address = r.integer(n, p, 0, kMaxAddress);
  });
  r.field(node, "status", path, require, [&](const YAML::Node& n, const std::string& p) {
    a.status_address = r.integer(n, p, 0, kMaxAddress);
  });
  const std::vector<std::pair<const char*, ValueRegister AxisMap::*>> values = {
      {"target_position", &AxisMap::target_position},
      {"target_rate", &AxisMap::target_rate},
      {"max_rate", &AxisMap::max_rate},
      {"accel", &AxisMap::accel},
      {"actual_position", &AxisMap::actual_position},
      {"actual_rate", &AxisMap::actual_rate}};
  for (const auto& [key, member] : values)
    r.field(node, key, path, require, [&](const YAML::Node& n, const std::string& p) {
      a.*member = read_value_register(r, n, p, a.*member, require);
    });
  return a;
}

void read_bits(const Reader& r, const YAML::Node& node, const std::string& path,
               const std::vector<std::pair<const char*, int*>>& bits, bool require) {
  std::vector<std::string> keys;
  for (const auto& b : bits) keys.emplace_back(b.first);
  r.expect_map(node, path, keys);
  for (const auto& [key, out] : bits)
    r.field(node, key, path, require, [&, out = out](const YAML::Node& n, const std::string& p) {
      *out = r.integer(n, p, -1, 15);
    });
}

void read_codes(const Reader& r, const YAML::Node& node, const std::string& path,
                const std::vector<std::pair<const char*, int*>>& codes, bool require) {
  std::vector<std::string> keys;
  for (const auto& c : codes) keys.emplace_back(c.first);
  r.expect_map(node, path, keys);
  for (const auto& [key, out] : codes)
    r.field(node, key, path, require, [&, out = out](const YAML::Node& n, const std::string& p) {
      *out = r.integer(n, p, 0, 65535);
    });
}

RegisterMap read_register_map(const Reader& r, const YAML::Node& node, const std::string& path) {
  if (node.IsScalar()) {
    if (node.Scalar() != "TT-MB-1")
      r.fail(node,
             fmt::format("{}: unknown built-in map '{}' (built in: TT-MB-1; or write the map out)",
                         path, node.Scalar()));
    return turntable::tt_mb_1_map();
  }
  r.expect_map(node, path,
               {"base", "name", "word_order", "position_range", "heartbeat_period_ms", "registers",
                "status_bits", "axis_status_bits", "commands", "modes", "fault_codes", "axes"});
  RegisterMap map = turntable::tt_mb_1_map();
  bool require = true;
  if (const YAML::Node base = node["base"]) {
    if (r.string(base, path + ".base") != "TT-MB-1")
      r.fail(base, fmt::format("{}.base: unknown built-in map '{}' (built in: TT-MB-1)", path,
                               base.Scalar()));
    require = false;  // fields left out keep their TT-MB-1 values
  } else {
    map.fault_names.clear();
  }
  r.field(node, "name", path, require,
          [&](const YAML::Node& n, const std::string& p) { map.name = r.string(n, p); });
  r.field(node, "word_order", path, require, [&](const YAML::Node& n, const std::string& p) {
    const std::string o = r.string(n, p);
    if (o == "ABCD")
      map.word_order = WordOrder::kABCD;
    else if (o == "CDAB")
      map.word_order = WordOrder::kCDAB;
    else if (o == "BADC")
      map.word_order = WordOrder::kBADC;
    else if (o == "DCBA")
      map.word_order = WordOrder::kDCBA;
    else
      r.fail(n,
             fmt::format("{}: unknown word order '{}' (expected ABCD, CDAB, BADC or DCBA)", p, o));
  });
  r.field(node, "position_range", path, false, [&](const YAML::Node& n, const std::string& p) {
    const std::string o = r.string(n, p);
    if (o == "0_360")
      map.position_range = turntable::PositionRange::k0To360;
    else if (o == "pm180")
      map.position_range = turntable::PositionRange::kPlusMinus180;
    else
      r.fail(n, fmt::format("{}: unknown position range '{}' (expected 0_360 or pm180)", p, o));
  });
  r.field(node, "heartbeat_period_ms", path, false, [&](const YAML::Node& n, const std::string& p) {
    map.heartbeat_period_s = r.integer(n, p, 10, 200) / 1000.0;
  });
  r.field(node, "registers", path, require, [&](const YAML::Node& n, const std::string& p) {
    r.expect_map(
        n, p, {"status", "fault_code", "heartbeat", "command", "axis_count", "firmware_version"});
    const std::vector<std::tuple<const char*, int*, bool>> regs = {
        {"status", &map.status_address, true},
        {"fault_code", &map.fault_code_address, true},
        {"heartbeat", &map.heartbeat_address, true},
        {"command", &map.command_address, true},
        {"axis_count", &map.axis_count_address, false},
        {"firmware_version", &map.firmware_address, false}};
    for (const auto& [key, out, needed] : regs)
      r.field(n, key, p, require && needed,
              [&, out = out](const YAML::Node& v, const std::string& q) {
                *out = r.integer(v, q, -1, kMaxAddress);
              });
  });
  auto& sb = map.status_bits;
  r.field(node, "status_bits", path, require, [&](const YAML::Node& n, const std::string& p) {
    read_bits(r, n, p,
              {{"ready", &sb.ready},
               {"all_in_position", &sb.all_in_position},
               {"any_moving", &sb.any_moving},
               {"fault", &sb.fault},
               {"emergency_stop", &sb.emergency_stop},
               {"remote_enabled", &sb.remote_enabled}},
              require);
  });
  auto& ab = map.axis_status_bits;
  r.field(node, "axis_status_bits", path, require, [&](const YAML::Node& n, const std::string& p) {
    read_bits(r, n, p,
              {{"in_position", &ab.in_position},
               {"moving", &ab.moving},
               {"limit", &ab.limit},
               {"fault", &ab.fault}},
              require);
  });
  auto& c = map.commands;
  r.field(node, "commands", path, require, [&](const YAML::Node& n, const std::string& p) {
    read_codes(r, n, p,
               {{"enable", &c.enable},
                {"disable", &c.disable},
                {"stop_all", &c.stop_all},
                {"clear_fault", &c.clear_fault},
                {"execute", &c.execute}},
               require);
  });
  r.field(node, "modes", path, require, [&](const YAML::Node& n, const std::string& p) {
    read_codes(r, n, p, {{"position", &map.modes.position}, {"rate", &map.modes.rate}}, require);
  });
  r.field(node, "fault_codes", path, false, [&](const YAML::Node& n, const std::string& p) {
    if (!n.IsMap()) r.fail(n, p + ": expected a mapping of fault code to text");
    for (const auto& kv : n)
      map.fault_names[r.integer(kv.first, p, 0, 65535)] = r.string(kv.second, p);
  });
  r.field(node, "axes", path, require, [&](const YAML::Node& n, const std::string& p) {
    r.expect_map(n, p, {"outer", "middle", "inner"});
    for (int k = 0; k < turntable::kAxisCount; ++k) {
      const std::string name = turntable::axis_name(static_cast<Axis>(k));
      auto& axis = map.axes[static_cast<std::size_t>(k)];
      r.field(n, name, p, require, [&](const YAML::Node& a, const std::string& q) {
        axis = read_axis_map(r, a, q, axis, require);
      });
    }
  });
  if (const std::string problem = turntable::validate(map); !problem.empty())
    r.fail(node, fmt::format("{}: {}", path, problem));
  return map;
}

void check_link(const Reader& r, const YAML::Node& node, const std::string& link) {
  auto bad = [&](const std::string& why) {
    r.fail(node, fmt::format("unit.link: '{}' {} (expected serial:/dev/ttyUSB0?baud=460800, "
                             "tcp:HOST:PORT or sim)",
                             link, why));
  };
  if (link == "sim") return;
  if (link.rfind("serial:", 0) == 0) {
    const std::string rest = link.substr(7);
    const auto q = rest.find('?');
    if (rest.substr(0, q).empty()) bad("has no device");
    if (q != std::string::npos) {
      std::stringstream params(rest.substr(q + 1));
      std::string param;
      while (std::getline(params, param, '&')) {
        const auto eq = param.find('=');
        if (eq == std::string::npos || param.substr(eq + 1).empty())
          bad("has a parameter without a value: '" + param + "'");
        const std::string key = param.substr(0, eq);
        const std::string value = param.substr(eq + 1);
        if (key == "baud" && value.find_first_not_of("0123456789") != std::string::npos)
          bad("has a non-numeric baud rate");
      }
    }
    return;
  }
  if (link.rfind("tcp:", 0) == 0) {
    const std::string rest = link.substr(4);
    const auto colon = rest.rfind(':');
    if (colon == std::string::npos || colon == 0) bad("needs a host and a port");
    const std::string port = rest.substr(colon + 1);
    if (port.empty() || port.find_first_not_of("0123456789") != std::string::npos ||
        port.size() > 5 || std::stoi(port) < 1 || std::stoi(port) > 65535)
      bad("has no valid port (1..65535)");
    return;
  }
  bad("is not a link spec");
}

StationTurntable read_turntable(const Reader& r, const YAML::Node& node) {
  const std::string path = "turntable";
  if (!node.IsMap()) r.fail(node, "turntable: expected a mapping");
  StationTurntable t;
  const YAML::Node type = r.required(node, "type", path);
  const std::string kind = r.string(type, "turntable.type");
  const std::vector<std::string> common = {"type", "unit_id", "timeout_ms", "retries", "map"};
  auto with = [&](std::vector<std::string> extra) {
    extra.insert(extra.end(), common.begin(), common.end());
    return extra;
  };
  auto& m = t.modbus;
  if (kind == "simulated") {
    t.kind = TurntableKind::kSimulated;
    r.expect_map(node, path, {"type"});
    return t;
  } else if (kind == "modbus_tcp") {
    t.kind = TurntableKind::kModbusTcp;
    r.expect_map(node, path, with({"host", "port"}));
    m.endpoint.transport = turntable::ModbusTransport::kTcp;
    m.endpoint.host = r.string(r.required(node, "host", path), "turntable.host");
    if (m.endpoint.host.empty()) r.fail(node["host"], "turntable.host: must not be empty");
    r.field(node, "port", path, false, [&](const YAML::Node& n, const std::string& p) {
      m.endpoint.port = r.integer(n, p, 1, 65535);
    });
  } else if (kind == "modbus_rtu") {
    t.kind = TurntableKind::kModbusRtu;
    r.expect_map(node, path, with({"device", "baud", "parity", "data_bits", "stop_bits"}));
    m.endpoint.transport = turntable::ModbusTransport::kRtu;
    m.endpoint.device = r.string(r.required(node, "device", path), "turntable.device");
    if (m.endpoint.device.empty()) r.fail(node["device"], "turntable.device: must not be empty");
    r.field(node, "baud", path, false, [&](const YAML::Node& n, const std::string& p) {
      m.endpoint.baud = r.integer(n, p, 300, 4000000);
    });
    r.field(node, "parity", path, false, [&](const YAML::Node& n, const std::string& p) {
      const std::string v = r.string(n, p);
      if (v != "N" && v != "E" && v != "O") r.fail(n, p + ": expected N, E or O");
      m.endpoint.parity = v[0];
    });
    r.field(node, "data_bits", path, false, [&](const YAML::Node& n, const std::string& p) {
      m.endpoint.data_bits = r.integer(n, p, 5, 8);
    });
    r.field(node, "stop_bits", path, false, [&](const YAML::Node& n, const std::string& p) {
      m.endpoint.stop_bits = r.integer(n, p, 1, 2);
    });
  } else {
    r.fail(type,
           fmt::format(
               "turntable.type: unknown type '{}' (expected simulated, modbus_tcp or modbus_rtu)",
               kind));
  }
  r.field(node, "unit_id", path, false,
          [&](const YAML::Node& n, const std::string& p) { m.unit_id = r.integer(n, p, 0, 247); });
  r.field(node, "timeout_ms", path, false, [&](const YAML::Node& n, const std::string& p) {
    m.response_timeout_s = r.integer(n, p, 10, 60000) / 1000.0;
  });
  r.field(node, "retries", path, false,
          [&](const YAML::Node& n, const std::string& p) { m.retries = r.integer(n, p, 0, 10); });
  r.field(node, "map", path, false,
          [&](const YAML::Node& n, const std::string& p) { m.map = read_register_map(r, n, p); });
  return t;
}

turntable::StationLimits read_limits(const Reader& r, const YAML::Node& node) {
  turntable::StationLimits limits;
  r.expect_map(node, "limits", {"outer", "middle", "inner"});
  for (int k = 0; k < turntable::kAxisCount; ++k) {
    const std::string name = turntable::axis_name(static_cast<Axis>(k));
    const YAML::Node a = r.required(node, name, "limits");
    const std::string path = "limits." + name;
    r.expect_map(a, path, {"max_rate_dps", "max_accel_dps2"});
    auto& lim = limits.axes[static_cast<std::size_t>(k)];
    lim.max_rate_dps =
        r.number(r.required(a, "max_rate_dps", path), path + ".max_rate_dps", 1e-6, kMaxLimit);
    lim.max_accel_dps2 =
        r.number(r.required(a, "max_accel_dps2", path), path + ".max_accel_dps2", 1e-6, kMaxLimit);
  }
  return limits;
}

}  // namespace

Station parse_station(std::string_view text, std::string_view source_name) {
  const Reader r{std::string(source_name)};
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::ParserException& e) {
    throw InputError(
        fmt::format("{}:{}:{}: {}", source_name, e.mark.line + 1, e.mark.column + 1, e.msg));
  }
  if (!root.IsMap())
    r.fail(root, "a station file is a mapping (station, turntable, unit, site, limits)");
  r.expect_map(root, "the station file",
               {"station", "description", "turntable", "unit", "site", "limits"});
  Station s;
  s.id = r.string(r.required(root, "station", ""), "station");
  if (s.id.empty() ||
      s.id.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_.-") !=
          std::string::npos)
    r.fail(root["station"], "station: the id must be non-empty letters, digits, '_', '.' or '-'");
  if (root["description"]) s.description = r.string(root["description"], "description");
  s.turntable = read_turntable(r, r.required(root, "turntable", ""));

  const YAML::Node unit = r.required(root, "unit", "");
  r.expect_map(unit, "unit", {"link"});
  const YAML::Node link = r.required(unit, "link", "unit");
  s.unit_link = r.string(link, "unit.link");
  check_link(r, link, s.unit_link);

  const YAML::Node site = r.required(root, "site", "");
  r.expect_map(site, "site",
               {"latitude_deg", "longitude_deg", "height_m", "table_zero_azimuth_deg"});
  s.site.lat_deg = r.number(r.required(site, "latitude_deg", "site"), "site.latitude_deg", -90, 90);
  s.site.lon_deg =
      r.number(r.required(site, "longitude_deg", "site"), "site.longitude_deg", -180, 360);
  s.site.height_m = r.number(r.required(site, "height_m", "site"), "site.height_m", -1000, 10000);
  s.site.table_zero_azimuth_deg = r.number(r.required(site, "table_zero_azimuth_deg", "site"),
                                           "site.table_zero_azimuth_deg", -360, 360);

  s.limits = read_limits(r, r.required(root, "limits", ""));
  s.turntable.modbus.limits = s.limits;
  s.source = std::string(source_name);
  s.text = std::string(text);
  s.sha256 = sha256_hex(text);
  return s;
}

Station load_station(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open station file", path.string()));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(fmt::format("{}: cannot read station file", path.string()));
  return parse_station(text.str(), path.string());
}

Station default_sim_station() {
  // Kept as text so that the built-in station is traced (text + sha256) like a file.
  static constexpr std::string_view kText = R"(station: sim
description: Built-in in-process simulated rig (virtual time)
turntable:
  type: simulated
unit:
  link: sim
site:
  latitude_deg: 40.0
  longitude_deg: 116.0
  height_m: 50.0
  table_zero_azimuth_deg: 0.0
limits:
  outer: {max_rate_dps: 60, max_accel_dps2: 100}
  middle: {max_rate_dps: 60, max_accel_dps2: 100}
  inner: {max_rate_dps: 60, max_accel_dps2: 100}
)";
  return parse_station(kText, "<built-in>");
}

turntable::ModbusOptions modbus_options(const Station& station) {
  turntable::ModbusOptions options = station.turntable.modbus;
  options.limits = station.limits;
  return options;
}

}  // namespace hilt::harness
