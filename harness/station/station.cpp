#include "harness/station/station.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <vector>

#include "core/error.hpp"
#include "core/sha256.hpp"
#include "harness/station/register_map_reader.hpp"
#include "harness/station/station_units.hpp"
#include "procedures/yaml_reader/yaml_reader.hpp"

namespace hilt::station {

using turntable::Axis;

namespace {

using yaml_reader::Choice;
using yaml_reader::Need;
using yaml_reader::Range;
using yaml_reader::YamlReader;

// Station limits: a typo guard, not a physical limit.
constexpr Range kRateLimit{1e-6, 10000.0, "deg/s"};
constexpr Range kAccelLimit{1e-6, 10000.0, "deg/s^2"};

constexpr std::array<Choice<TurntableKind>, 6> kTurntableKinds = {
    {{"simulated", TurntableKind::kSimulated},
     {"sim", TurntableKind::kSimulated},
     {"modbus_tcp", TurntableKind::kModbusTcp},
     {"modbus_rtu", TurntableKind::kModbusRtu},
     {"acl_tcp", TurntableKind::kAclTcp},
     {"acl_serial", TurntableKind::kAclSerial}}};
constexpr std::array<Choice<turntable::AclFraming>, 2> kAclFramings = {
    {{"prefixed", turntable::AclFraming::kPrefixed}, {"line", turntable::AclFraming::kLine}}};
constexpr std::array<Choice<turntable::AclByteOrder>, 2> kAclByteOrders = {
    {{"little", turntable::AclByteOrder::kLittle}, {"big", turntable::AclByteOrder::kBig}}};
constexpr std::array<Choice<turntable::AclTrailer>, 4> kAclTrailers = {
    {{"none", turntable::AclTrailer::kNone},
     {"lf", turntable::AclTrailer::kLf},
     {"crlf", turntable::AclTrailer::kCrLf},
     {"nul", turntable::AclTrailer::kNul}}};
constexpr std::array<Choice<turntable::AclTerminator>, 2> kAclTerminators = {
    {{"lf", turntable::AclTerminator::kLf}, {"crlf", turntable::AclTerminator::kCrLf}}};
constexpr std::array<Choice<bool>, 2> kAclResets = {{{"no_axis", false}, {"with_axis", true}}};
using ProfileLimits = turntable::AclOptions::ProfileLimits;
constexpr std::array<Choice<ProfileLimits>, 3> kAclProfileLimits = {
    {{"legacy", ProfileLimits::kLegacy},
     {"axis_first", ProfileLimits::kAxisFirst},
     {"none", ProfileLimits::kNone}}};
constexpr std::array<Choice<char>, 3> kParities = {{{"N", 'N'}, {"E", 'E'}, {"O", 'O'}}};

// The fields every Modbus turntable has, after its endpoint's.
std::vector<std::string> modbus_fields(std::vector<std::string> endpoint_fields) {
  for (const char* key :
       {"type", "unit_id", "timeout_ms", "retries", "map", "foreign_master_watch_ms"})
    endpoint_fields.emplace_back(key);
  return endpoint_fields;
}

void read_tcp_endpoint(YamlReader& r, const YAML::Node& node, turntable::ModbusEndpoint& e) {
  r.mapping(node, "turntable", modbus_fields({"host", "port"}));
  e.transport = turntable::ModbusTransport::kTcp;
  r.read(node, "host", "turntable", e.host, Need::kRequired);
  r.read(node, "port", "turntable", e.port, {1, 65535});
}

void read_rtu_endpoint(YamlReader& r, const YAML::Node& node, turntable::ModbusEndpoint& e) {
  r.mapping(node, "turntable",
            modbus_fields({"device", "baud", "parity", "data_bits", "stop_bits"}));
  e.transport = turntable::ModbusTransport::kRtu;
  r.read(node, "device", "turntable", e.device, Need::kRequired);
  r.read(node, "baud", "turntable", e.baud, {300, 4000000});
  r.read(node, "parity", "turntable", e.parity, kParities);
  r.read(node, "data_bits", "turntable", e.data_bits, {5, 8});
  r.read(node, "stop_bits", "turntable", e.stop_bits, {1, 2});
}

// axes: {outer: 1, middle: 2, inner: 3}: the controller's axis numbers (a 2-axis table omits one).
void read_acl_axes(YamlReader& r, const YAML::Node& node,
                   std::array<int, turntable::kAxisCount>& axes) {
  const YAML::Node map = r.field(node, "axes", "turntable", Need::kOptional);
  if (!map || !r.mapping(map, "turntable.axes", {"outer", "middle", "inner"})) return;
  for (int k = 0; k < turntable::kAxisCount; ++k) {
    const std::string name = turntable::axis_name(static_cast<Axis>(k));
    auto& n = axes[static_cast<std::size_t>(k)];
    n = 0;
    r.read(map, name, "turntable.axes", n, {1, 6});
  }
  for (int a = 0; a < turntable::kAxisCount; ++a)
    for (int b = a + 1; b < turntable::kAxisCount; ++b)
      if (axes[static_cast<std::size_t>(a)] > 0 &&
          axes[static_cast<std::size_t>(a)] == axes[static_cast<std::size_t>(b)])
        r.problem(map, fmt::format("turntable.axes: {} and {} are both axis {}",
                                   turntable::axis_name(static_cast<Axis>(a)),
                                   turntable::axis_name(static_cast<Axis>(b)),
                                   axes[static_cast<std::size_t>(a)]));
  if (axes[0] <= 0 || axes[2] <= 0)
    r.problem(map, "turntable.axes needs at least outer and inner (a 2-axis table has no middle)");
}

// An ACUTROL3000 controller in ACL (docs/turntable.md "ACL driver"); every setting the manuals
// leave open has the lab interface document's default.
void read_acl(YamlReader& r, const YAML::Node& node, TurntableKind kind, turntable::AclOptions& a) {
  std::vector<std::string> fields = {
      "type",           "axes",       "framing",  "byte_order",      "trailer",
      "terminator",     "timeout_ms", "retries",  "interlock_reset", "reset_faulted_on_enable",
      "profile_limits", "window_deg", "dwell_ms", "keeper",          "keeper_record"};
  if (kind == TurntableKind::kAclTcp) {
    fields.insert(fields.end(), {"host", "port"});
    r.mapping(node, "turntable", fields);
    a.transport = turntable::AclTransport::kTcp;
    r.read(node, "host", "turntable", a.host, Need::kRequired);
    r.read(node, "port", "turntable", a.port, {1, 65535});
  } else {
    fields.insert(fields.end(), {"device", "baud"});
    r.mapping(node, "turntable", fields);
    a.transport = turntable::AclTransport::kSerial;
    r.read(node, "device", "turntable", a.device, Need::kRequired);
    r.read(node, "baud", "turntable", a.baud, {1200, 460800});
  }
  read_acl_axes(r, node, a.axes);
  r.read(node, "framing", "turntable", a.framing, kAclFramings);
  r.read(node, "byte_order", "turntable", a.byte_order, kAclByteOrders);
  r.read(node, "trailer", "turntable", a.trailer, kAclTrailers);
  r.read(node, "terminator", "turntable", a.terminator, kAclTerminators);
  int timeout_ms = 0;
  if (r.read(node, "timeout_ms", "turntable", timeout_ms, {10, 60000, "ms"}))
    a.response_timeout_s = timeout_ms / 1000.0;
  r.read(node, "retries", "turntable", a.retries, {0, 10});
  r.read(node, "interlock_reset", "turntable", a.reset_with_axis, kAclResets);
  r.read(node, "reset_faulted_on_enable", "turntable", a.reset_faulted_on_enable);
  r.read(node, "profile_limits", "turntable", a.profile_limits, kAclProfileLimits);
  r.read(node, "window_deg", "turntable", a.window_deg, {1e-6, 1.0, "deg"});
  int dwell_ms = 0;
  if (r.read(node, "dwell_ms", "turntable", dwell_ms, {0, 60000, "ms"}))
    a.dwell_s = dwell_ms / 1000.0;
  r.read(node, "keeper", "turntable", a.keeper);
  r.read(node, "keeper_record", "turntable", a.keeper_record);
}

StationTurntable read_turntable(YamlReader& r, const YAML::Node& node) {
  StationTurntable t;
  if (!node.IsMap() && !node.IsNull()) {
    r.problem(node, "turntable must be a mapping of fields");
    return t;
  }
  // Which other fields belong here depends on the type: without one, nothing more to check.
  if (!r.read(node, "type", "turntable", t.kind, kTurntableKinds, Need::kRequired)) return t;
  auto& m = t.modbus;
  switch (t.kind) {
    case TurntableKind::kSimulated:
      r.mapping(node, "turntable", {"type"});
      return t;
    case TurntableKind::kModbusTcp:
      read_tcp_endpoint(r, node, m.endpoint);
      break;
    case TurntableKind::kModbusRtu:
      read_rtu_endpoint(r, node, m.endpoint);
      break;
    case TurntableKind::kAclTcp:
    case TurntableKind::kAclSerial:
      read_acl(r, node, t.kind, t.acl);
      return t;
  }
  r.read(node, "unit_id", "turntable", m.unit_id, {0, 247});
  int timeout_ms = 0;
  if (r.read(node, "timeout_ms", "turntable", timeout_ms, {10, 60000, "ms"}))
    m.response_timeout_s = timeout_ms / 1000.0;
  r.read(node, "retries", "turntable", m.retries, {0, 10});
  int watch_ms = 0;
  if (r.read(node, "foreign_master_watch_ms", "turntable", watch_ms, {0, 10000, "ms"}))
    m.foreign_master_watch_s = watch_ms / 1000.0;
  if (const YAML::Node map = r.field(node, "map", "turntable", Need::kOptional))
    m.map = read_register_map(r, map, "turntable.map");
  return t;
}

UnitGrade read_grade(YamlReader& r, const YAML::Node& node, const std::string& path) {
  UnitGrade grade;
  if (!r.mapping(node, path, {"gyro_arw_dpsh", "accel_vrw_ug_rhz"})) return grade;
  r.read(node, "gyro_arw_dpsh", path, grade.gyro_arw_dpsh, {1e-7, 10, "deg/sqrt(h)"});
  r.read(node, "accel_vrw_ug_rhz", path, grade.accel_vrw_ug_rhz, {1e-4, 1e4, "ug/sqrt(Hz)"});
  return grade;
}

UnitGrade read_unit_grade(YamlReader& r, const YAML::Node& unit) {
  const YAML::Node node = r.field(unit, "grade", "unit", Need::kOptional);
  return node ? read_grade(r, node, "unit.grade") : UnitGrade{};
}

Site read_site(YamlReader& r, const YAML::Node& node) {
  Site site;
  r.mapping(node, "site", {"latitude_deg", "longitude_deg", "height_m", "table_zero_azimuth_deg"});
  r.read(node, "latitude_deg", "site", site.lat_deg, {-90, 90, "deg"}, Need::kRequired);
  r.read(node, "longitude_deg", "site", site.lon_deg, {-180, 360, "deg"}, Need::kRequired);
  r.read(node, "height_m", "site", site.height_m, {-1000, 10000, "m"}, Need::kRequired);
  r.read(node, "table_zero_azimuth_deg", "site", site.table_zero_azimuth_deg, {-360, 360, "deg"},
         Need::kRequired);
  return site;
}

turntable::StationLimits read_limits(YamlReader& r, const YAML::Node& node) {
  turntable::StationLimits limits;
  r.mapping(node, "limits", {"outer", "middle", "inner"});
  for (int k = 0; k < turntable::kAxisCount; ++k) {
    const std::string name = turntable::axis_name(static_cast<Axis>(k));
    const YAML::Node axis = r.field(node, name, "limits", Need::kRequired);
    if (!axis) continue;
    const std::string path = "limits." + name;
    r.mapping(axis, path, {"max_rate_dps", "max_accel_dps2"});
    auto& lim = limits.axes[static_cast<std::size_t>(k)];
    r.read(axis, "max_rate_dps", path, lim.max_rate_dps, kRateLimit, Need::kRequired);
    r.read(axis, "max_accel_dps2", path, lim.max_accel_dps2, kAccelLimit, Need::kRequired);
  }
  return limits;
}

// procedures: {allowed: [NAME, ...], default: NAME}: what the panel offers (hilt serve); the
// default is the first allowed unless named.
StationProcedures read_procedures(YamlReader& r, const YAML::Node& node) {
  StationProcedures p;
  if (!r.mapping(node, "procedures", {"allowed", "default"})) return p;
  const YAML::Node allowed = r.field(node, "allowed", "procedures", Need::kRequired);
  if (!allowed) return p;
  if (!allowed.IsSequence() || allowed.size() == 0) {
    r.problem(allowed, "procedures.allowed must be a non-empty list of procedure names or files");
    return p;
  }
  p.allowed.clear();
  for (const YAML::Node& name : allowed) {
    const std::optional<std::string> text = r.text(name, "procedures.allowed");
    if (text && text->empty()) r.problem(name, "procedures.allowed has an empty name");
    if (text) p.allowed.push_back(*text);
  }
  if (p.allowed.empty()) return p;
  p.default_name = p.allowed.front();
  if (r.read(node, "default", "procedures", p.default_name) &&
      std::find(p.allowed.begin(), p.allowed.end(), p.default_name) == p.allowed.end())
    r.problem(node["default"],
              fmt::format("procedures.default '{}' is not in procedures.allowed ({})",
                          p.default_name, fmt::join(p.allowed, ", ")));
  return p;
}

// Letters, digits, '_', '.' and '-': the id goes into file names and the results database.
void read_station_id(YamlReader& r, const YAML::Node& root, std::string& id) {
  if (!r.read(root, "station", "", id, Need::kRequired)) return;
  if (id.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_.-") !=
      std::string::npos)
    r.problem(root["station"],
              fmt::format("station must be letters, digits, '_', '.' or '-', not '{}'", id));
}

// fleet: {url: postgresql://USER@HOST:PORT/DB}: a PostgreSQL URL without a password.
std::string read_fleet(YamlReader& r, const YAML::Node& node) {
  std::string url;
  r.mapping(node, "fleet", {"url"});
  if (!r.read(node, "url", "fleet", url, Need::kRequired)) return url;
  const YAML::Node at = node["url"];
  const std::string_view scheme = url.starts_with("postgresql://") ? "postgresql://"
                                  : url.starts_with("postgres://") ? "postgres://"
                                                                   : "";
  if (scheme.empty()) {
    r.problem(at, "fleet.url must be a PostgreSQL URL, postgresql://USER@HOST:PORT/DATABASE");
    return url;
  }
  const std::string_view rest = std::string_view(url).substr(scheme.size());
  const std::size_t at_sign = rest.find('@');
  const std::size_t host_end = rest.find_first_of("/?");
  const bool user_password = at_sign != std::string_view::npos &&
                             (host_end == std::string_view::npos || at_sign < host_end) &&
                             rest.substr(0, at_sign).find(':') != std::string_view::npos;
  if (user_password || url.find("password=") != std::string::npos) {
    // The message must not repeat the URL: it holds the password.
    r.problem(at,
              "fleet.url must not carry a password (the station file's text and sha256 are "
              "recorded with every run): put it in ~/.pgpass (or PGPASSFILE) or PGPASSWORD");
  }
  return url;
}

}  // namespace

bool is_acl(TurntableKind kind) noexcept {
  return kind == TurntableKind::kAclTcp || kind == TurntableKind::kAclSerial;
}

const char* to_string(TurntableKind kind) noexcept {
  for (const Choice<TurntableKind>& c : kTurntableKinds)
    if (c.value == kind) return c.name.data();  // the names are literals: NUL-terminated
  return "?";
}

Station parse_station(std::string_view text, std::string_view source_name) {
  YamlReader r(std::string(source_name), "the station file");
  const std::optional<YAML::Node> root = r.load(text);
  if (root && !root->IsMap())
    r.problem(*root, "a station file is a mapping (station, turntable, unit, site, limits)");
  r.throw_if_problems();  // nothing more to check without a mapping

  Station s;
  r.mapping(*root, "",
            {"station", "description", "turntable", "unit", "units", "unit_grade", "site", "limits",
             "procedures", "fleet"});
  read_station_id(r, *root, s.id);
  r.read(*root, "description", "", s.description);
  if (const YAML::Node node = r.field(*root, "turntable", "", Need::kRequired))
    s.turntable = read_turntable(r, node);
  const YAML::Node units = r.field(*root, "units", "", Need::kOptional);
  if (units && (*root)["unit"]) {
    r.problem(units, "give unit: (one unit) or units: (a fixture's sockets), not both");
  } else if (units) {
    s.sockets = read_units(r, units);
    if (const YAML::Node grade = r.field(*root, "unit_grade", "", Need::kOptional))
      s.unit_grade = read_grade(r, grade, "unit_grade");
  } else if (const YAML::Node node = r.field(*root, "unit", "", Need::kRequired)) {
    s.sockets = {read_single_unit(r, node)};
    if (node.IsMap()) s.unit_grade = read_unit_grade(r, node);
    if ((*root)["unit_grade"])
      r.problem((*root)["unit_grade"], "unit_grade goes with units:; under unit: it is grade");
  }
  if (!s.sockets.empty()) s.unit_link = s.sockets.front().link;
  if (const YAML::Node node = r.field(*root, "site", "", Need::kRequired))
    s.site = read_site(r, node);
  if (const YAML::Node node = r.field(*root, "limits", "", Need::kRequired))
    s.limits = read_limits(r, node);
  if (const YAML::Node node = r.field(*root, "procedures", "", Need::kOptional))
    s.procedures = read_procedures(r, node);
  if (const YAML::Node node = r.field(*root, "fleet", "", Need::kOptional))
    s.fleet_url = read_fleet(r, node);
  r.throw_if_problems();

  s.turntable.modbus.limits = s.limits;
  s.turntable.acl.limits = s.limits;
  s.source = std::string(source_name);
  s.text = std::string(text);
  s.sha256 = sha256_hex(text);
  return s;
}

Station load_station(const std::filesystem::path& path) {
  return parse_station(yaml_reader::read_input_file(path, "station file"), path.string());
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

}  // namespace hilt::station

namespace hilt::station {

turntable::AclOptions acl_options(const Station& station) {
  turntable::AclOptions options = station.turntable.acl;
  options.limits = station.limits;
  return options;
}

}  // namespace hilt::station
