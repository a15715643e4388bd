#pragma once
// One parser per step type of a procedure file (docs/procedures.md, "Step types"); each checks its
// fields, their ranges (the ICD's, the station's limits for turntable motion) and names the step
// when the file does not.
#include <optional>

#include "procedures/procedure.hpp"
#include "procedures/yaml_reader/yaml_reader.hpp"
#include "turntable/limits.hpp"

namespace hilt::procedures {

// The step `item` (a mapping with one key, the step type) of the list, at `index`; nullopt when
// it is not a step at all (problems go to `reader`; a step with bad fields is still returned).
std::optional<Step> parse_step(yaml_reader::YamlReader& reader, const YAML::Node& item,
                               std::size_t index, const turntable::StationLimits& limits);

}  // namespace hilt::procedures
