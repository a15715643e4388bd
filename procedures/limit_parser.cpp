#include "procedures/limit_parser.hpp"

#include <fmt/format.h>

#include <optional>

#include "procedures/measurements.hpp"

namespace hilt::procedures {

using yaml_reader::kAnyNumber;
using yaml_reader::Need;
using yaml_reader::YamlReader;
namespace {

std::optional<Limit> parse_limit(YamlReader& r, const YAML::Node& node, const std::string& path,
                                 bool nested);

// {name: N, any_of: [limit, limit, ...]}: passes when one alternative passes.
std::optional<Limit> parse_any_of(YamlReader& r, const YAML::Node& node, const std::string& path,
                                  bool nested) {
  if (nested) {
    r.problem(node["any_of"], path + ": any_of cannot be nested");
    return std::nullopt;
  }
  r.mapping(node, path, {"name", "any_of"});
  Limit limit;
  limit.pos = YamlReader::pos(node);
  if (!r.read(node, "name", path, limit.name, Need::kRequired)) return std::nullopt;
  const YAML::Node alternatives = node["any_of"];
  if (!alternatives.IsSequence() || alternatives.size() < 2) {
    r.problem(alternatives, path + ".any_of must be a list of at least two limits");
    return std::nullopt;
  }
  for (std::size_t i = 0; i < alternatives.size(); ++i) {
    const std::string item = path + ".any_of[" + std::to_string(i) + "]";
    if (std::optional<Limit> alternative = parse_limit(r, alternatives[i], item, true))
      limit.any_of.push_back(std::move(*alternative));
  }
  return limit;
}

// {measurement: linear, expected: true}
void parse_boolean_bound(YamlReader& r, const YAML::Node& node, const std::string& path,
                         Limit& limit) {
  if (node["low"] || node["high"] || node["max_abs"])
    r.problem(node, path + ": " + limit.name +
                        " is true/false: use 'expected: true' or 'expected: false'");
  if (node["marginal_low"] || node["marginal_high"] || node["marginal_max_abs"])
    r.problem(node, path + ": " + limit.name + " is true/false: it has no marginal band");
  r.read(node, "expected", path, limit.expected);
  if (!node["expected"])
    r.problem(node, path + ": " + limit.name + " needs 'expected: true' or 'expected: false'");
}

// The marginal band inside the pass band: marginal_low/marginal_high or marginal_max_abs.
void parse_marginal_band(YamlReader& r, const YAML::Node& node, const std::string& path,
                         Limit& limit) {
  r.read(node, "marginal_low", path, limit.marginal_low, kAnyNumber);
  r.read(node, "marginal_high", path, limit.marginal_high, kAnyNumber);
  std::optional<double> max_abs;
  if (r.read(node, "marginal_max_abs", path, max_abs, kAnyNumber)) {
    if (limit.marginal_low || limit.marginal_high)
      r.problem(node["marginal_max_abs"],
                path + ": give marginal_max_abs or marginal_low/marginal_high, not both");
    if (*max_abs < 0) {
      r.problem(node["marginal_max_abs"], path + ".marginal_max_abs must not be negative");
    } else {
      limit.marginal_low = -*max_abs;
      limit.marginal_high = *max_abs;
    }
  }
  if (limit.marginal_low && limit.marginal_high && *limit.marginal_low > *limit.marginal_high)
    r.problem(node, path + ": marginal_low is above marginal_high");
  // The band lies inside the pass band: a marginal bound beyond a pass bound could never flag.
  if (limit.marginal_low && limit.low && *limit.marginal_low < *limit.low)
    r.problem(node, path + ": the marginal band must lie inside the pass band (marginal low " +
                        fmt::format("{}", *limit.marginal_low) + " is below low " +
                        fmt::format("{}", *limit.low) + ")");
  if (limit.marginal_high && limit.high && *limit.marginal_high > *limit.high)
    r.problem(node, path + ": the marginal band must lie inside the pass band (marginal high " +
                        fmt::format("{}", *limit.marginal_high) + " is above high " +
                        fmt::format("{}", *limit.high) + ")");
}

// {measurement: dt_ge_s, low: L, high: H} or {measurement: dt_ge_s, max_abs: M}
void parse_numeric_bounds(YamlReader& r, const YAML::Node& node, const std::string& path,
                          Limit& limit) {
  if (node["expected"])
    r.problem(node["expected"],
              path + ": " + limit.name + " is a number: use low, high or max_abs");
  r.read(node, "low", path, limit.low, kAnyNumber);
  r.read(node, "high", path, limit.high, kAnyNumber);
  std::optional<double> max_abs;
  if (r.read(node, "max_abs", path, max_abs, kAnyNumber)) {
    if (limit.low || limit.high)
      r.problem(node["max_abs"], path + ": give max_abs or low/high, not both");
    if (*max_abs < 0) r.problem(node["max_abs"], path + ".max_abs must not be negative");
    limit.low = -*max_abs;
    limit.high = *max_abs;
  }
  if (!node["low"] && !node["high"] && !node["max_abs"])
    r.problem(node, path + ": " + limit.name + " needs low, high or max_abs");
  if (limit.low && limit.high && *limit.low > *limit.high)
    r.problem(node, path + ": low is above high");
  parse_marginal_band(r, node, path, limit);
}

std::optional<Limit> parse_limit(YamlReader& r, const YAML::Node& node, const std::string& path,
                                 bool nested) {
  if (!node.IsMap()) {
    r.problem(node, path + " must be a mapping such as {measurement: dt_ge_s, max_abs: 2.0e-3}");
    return std::nullopt;
  }
  if (node["any_of"]) return parse_any_of(r, node, path, nested);
  r.mapping(node, path,
            {"measurement", "low", "high", "max_abs", "expected", "marginal_low", "marginal_high",
             "marginal_max_abs"});
  Limit limit;
  limit.pos = YamlReader::pos(node);
  if (!r.read(node, "measurement", path, limit.name, Need::kRequired)) return std::nullopt;
  const MeasurementInfo* info = find_limitable_measurement(limit.name);
  if (!info) {
    r.problem(node["measurement"], path + ": unknown measurement '" + limit.name +
                                       "' (see docs/procedures.md for the list)");
    return std::nullopt;
  }
  if (info->is_bool)
    parse_boolean_bound(r, node, path, limit);
  else
    parse_numeric_bounds(r, node, path, limit);
  return limit;
}

}  // namespace

std::vector<Limit> parse_limits(YamlReader& r, const YAML::Node& step, const std::string& path) {
  std::vector<Limit> limits;
  const YAML::Node node = r.field(step, "limits", path, Need::kOptional);
  if (!node) return limits;
  if (!node.IsSequence()) {
    r.problem(node, path + ".limits must be a list");
    return limits;
  }
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string item = path + ".limits[" + std::to_string(i) + "]";
    if (std::optional<Limit> limit = parse_limit(r, node[i], item, false))
      limits.push_back(std::move(*limit));
  }
  return limits;
}

}  // namespace hilt::procedures
