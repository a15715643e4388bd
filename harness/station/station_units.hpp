#pragma once
// The units a station tests at once: `unit:` (one unit, socket A) or `units:` (a fixture's
// sockets, each its own link and mounting on the table top; docs/batch.md). Internal to
// hilt::station: station.hpp declares the records.
#include <vector>

#include "harness/station/station.hpp"
#include "procedures/yaml_reader/yaml_reader.hpp"

namespace hilt::station {

// `unit: {link: SPEC, grade: {...}}`: socket A, no mounting. Problems go to `reader`.
Socket read_single_unit(yaml_reader::YamlReader& reader, const YAML::Node& unit);
// `units: [{socket: A, link: SPEC, mounting: {yaw_deg, pitch_deg, roll_deg}}, ...]`: at least one
// socket, names unique (a letter or a digit, upper case), links unique, "sim" for all or none.
std::vector<Socket> read_units(yaml_reader::YamlReader& reader, const YAML::Node& units);

}  // namespace hilt::station
