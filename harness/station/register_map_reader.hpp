#pragma once
// The `turntable.map` section of a station file: a turntable maker's register map as data
// (docs/turntable.md, "The register map"). Internal to hilt::station.
#include <string>

#include "procedures/yaml_reader/yaml_reader.hpp"
#include "turntable/register_map.hpp"

namespace hilt::station {

// "TT-MB-1", a complete map, or {base: TT-MB-1, ...} overriding only what it gives; validated
// (turntable::validate) when it has no problems of its own. Problems go to `reader`.
turntable::RegisterMap read_register_map(yaml_reader::YamlReader& reader, const YAML::Node& node,
                                         const std::string& path);

}  // namespace hilt::station
