#pragma once
// The `limits:` list of an estimate or verify step (docs/procedures.md, "Limits and measurements"):
// numeric bounds, booleans and any_of alternatives, checked against the known measurements.
#include <string>
#include <vector>

#include "procedures/procedure.hpp"
#include "procedures/yaml_reader/yaml_reader.hpp"

namespace hilt::procedures {

// The field `limits` of the step at `path` (none when absent); problems go to `reader`.
std::vector<Limit> parse_limits(yaml_reader::YamlReader& reader, const YAML::Node& step,
                                const std::string& path);

}  // namespace hilt::procedures
