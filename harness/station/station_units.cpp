#include "harness/station/station_units.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <set>

#include "core/error.hpp"
#include "rins_io/link_spec.hpp"

namespace hilt::station {

namespace {

using yaml_reader::Need;
using yaml_reader::Range;
using yaml_reader::YamlReader;

// A fixture has a few sockets; the name goes into file names, the database and the panel's ids.
constexpr std::size_t kMaxSockets = 16;

// "sim" (the in-process simulated unit) or a link spec that rins_io::parse_link_spec accepts.
std::string read_link(YamlReader& r, const YAML::Node& unit, const std::string& path) {
  std::string link = "sim";
  if (!r.read(unit, "link", path, link, Need::kRequired) || link == "sim") return link;
  try {
    rins_io::parse_link_spec(link);
  } catch (const InputError& e) {
    const bool known_kind = link.starts_with("serial:") || link.starts_with("tcp:");
    r.problem(unit["link"],
              fmt::format("{}.link: {}{}", path, e.what(), known_kind ? "" : ", or sim"));
  }
  return link;
}

Mounting read_mounting(YamlReader& r, const YAML::Node& node, const std::string& path) {
  Mounting m;
  if (!r.mapping(node, path, {"yaw_deg", "pitch_deg", "roll_deg"})) return m;
  r.read(node, "yaw_deg", path, m.yaw_deg, {-360, 360, "deg"});
  r.read(node, "pitch_deg", path, m.pitch_deg, {-90, 90, "deg"});
  r.read(node, "roll_deg", path, m.roll_deg, {-180, 180, "deg"});
  return m;
}

bool valid_socket_name(const std::string& name) {
  return name.size() == 1 &&
         ((name[0] >= 'A' && name[0] <= 'Z') || (name[0] >= '0' && name[0] <= '9'));
}

}  // namespace

Socket read_single_unit(YamlReader& r, const YAML::Node& unit) {
  r.mapping(unit, "unit", {"link", "grade"});
  Socket s;
  s.link = read_link(r, unit, "unit");
  return s;
}

std::vector<Socket> read_units(YamlReader& r, const YAML::Node& units) {
  std::vector<Socket> sockets;
  if (!units.IsSequence() || units.size() == 0 || units.size() > kMaxSockets) {
    r.problem(units, fmt::format("units must be a list of 1 to {} sockets, each {{socket: A, "
                                 "link: ..., mounting: {{yaw_deg: 0, pitch_deg: 0, roll_deg: 0}}}}",
                                 kMaxSockets));
    return sockets;
  }
  std::set<std::string> names, links;
  for (std::size_t i = 0; i < units.size(); ++i) {
    const YAML::Node node = units[i];
    const std::string path = fmt::format("units[{}]", i);
    if (!r.mapping(node, path, {"socket", "link", "mounting"})) continue;
    Socket s;
    if (r.read(node, "socket", path, s.name, Need::kRequired)) {
      if (!valid_socket_name(s.name))
        r.problem(node["socket"],
                  fmt::format("{}.socket '{}' must be one letter A-Z or digit", path, s.name));
      else if (!names.insert(s.name).second)
        r.problem(node["socket"], fmt::format("{}.socket '{}' is given twice", path, s.name));
    }
    s.link = read_link(r, node, path);
    if (s.link != "sim" && !links.insert(s.link).second)
      r.problem(node["link"],
                fmt::format("{}.link '{}' is another socket's too: each unit has its own line",
                            path, s.link));
    if (const YAML::Node m = r.field(node, "mounting", path, Need::kOptional))
      s.mounting = read_mounting(r, m, path + ".mounting");
    sockets.push_back(s);
  }
  const auto simulated = std::ranges::count(sockets, std::string("sim"), &Socket::link);
  if (simulated != 0 && simulated != static_cast<std::ptrdiff_t>(sockets.size()))
    r.problem(units,
              "units: 'sim' links run on the in-process simulated rig only: give every "
              "socket link 'sim', or none");
  return sockets;
}

}  // namespace hilt::station
