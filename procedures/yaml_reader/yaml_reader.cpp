#include "procedures/yaml_reader/yaml_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace hilt::yaml_reader {
namespace {

// "a, b or c".
std::string one_of_text(const std::vector<std::string_view>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += i + 1 == names.size() ? " or " : ", ";
    out += names[i];
  }
  return out;
}

std::string with_unit(std::string_view value, std::string_view unit) {
  return unit.empty() ? std::string(value) : fmt::format("{} {}", value, unit);
}

}  // namespace

std::string read_input_file(const std::filesystem::path& path, std::string_view what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open {}", path.string(), what));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(fmt::format("{}: cannot read {}", path.string(), what));
  return text.str();
}

YamlReader::YamlReader(std::string source, std::string document)
    : diagnostics_(std::move(source)), document_(std::move(document)) {}

std::optional<YAML::Node> YamlReader::load(std::string_view text) {
  try {
    return YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    const SourcePos at =
        e.mark.is_null() ? SourcePos{} : SourcePos{e.mark.line + 1, e.mark.column + 1};
    problem_at(at, "YAML syntax: " + e.msg);
    return std::nullopt;
  }
}

void YamlReader::problem(const YAML::Node& at, std::string message) {
  if (at.IsDefined() && at.IsNull())
    for (const auto& [value, key_pos] : empty_value_keys_)
      if (value.is(at)) return problem_at(key_pos, std::move(message));
  problem_at(pos(at), std::move(message));
}

void YamlReader::note_key(const YAML::Node& key, const YAML::Node& value) {
  if (value.IsDefined() && value.IsNull()) empty_value_keys_.emplace_back(value, pos(key));
}

void YamlReader::problem_at(SourcePos at, std::string message) {
  diagnostics_.add(at, std::move(message));
}

SourcePos YamlReader::pos(const YAML::Node& node) {
  if (!node.IsDefined()) return {};  // a missing field has no position (nor a Mark())
  const YAML::Mark mark = node.Mark();
  if (mark.is_null()) return {};
  return {mark.line + 1, mark.column + 1};
}

std::string YamlReader::join(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : fmt::format("{}.{}", path, key);
}

std::string YamlReader::describe(const std::string& path) const {
  return path.empty() ? document_ : path;
}

bool YamlReader::mapping(const YAML::Node& node, const std::string& path,
                         const std::vector<std::string>& known) {
  if (node.IsDefined() && node.IsNull()) return true;  // "key:" and nothing: no fields
  if (!node.IsMap()) {
    problem(node, describe(path) + " must be a mapping of fields");
    return false;
  }
  std::vector<std::string> sorted = known;
  std::sort(sorted.begin(), sorted.end());
  std::set<std::string> seen;
  for (const auto& kv : node) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "";
    if (!std::binary_search(sorted.begin(), sorted.end(), key))
      problem(kv.first, fmt::format("unknown field '{}' in {} (known: {})", key, describe(path),
                                    fmt::join(sorted, ", ")));
    else if (!seen.insert(key).second)
      problem(kv.first, fmt::format("duplicate field '{}' in {}", key, describe(path)));
  }
  return true;
}

YAML::Node YamlReader::field(const YAML::Node& map, std::string_view key, const std::string& path,
                             Need need) {
  // Indexing a scalar throws in yaml-cpp; mapping() has recorded that it is not a mapping. A null
  // node ("key:" and nothing) is a mapping without fields.
  if (map.IsDefined() && (map.IsMap() || map.IsNull())) {
    const YAML::Node node = map[std::string(key)];
    if (node && node.IsNull())
      for (const auto& kv : map)
        if (kv.first.IsScalar() && kv.first.Scalar() == key) note_key(kv.first, node);
    if (node) return node;
    if (need == Need::kRequired)
      problem(map, fmt::format("{} needs the field '{}'", describe(path), key));
  }
  return YAML::Node(YAML::NodeType::Undefined);
}

std::optional<double> YamlReader::number(const YAML::Node& node, const std::string& path,
                                         const Range& range) {
  double value = 0;
  if (!node.IsScalar()) {
    problem(node, path + " must be a number");
    return std::nullopt;
  }
  if (!YAML::convert<double>::decode(node, value) || !std::isfinite(value)) {
    problem(node, fmt::format("{} must be a number, not '{}'", path, node.Scalar()));
    return std::nullopt;
  }
  if (!in_range(node, path, value, range)) return std::nullopt;
  return value;
}

std::optional<long long> YamlReader::whole_number(const YAML::Node& node, const std::string& path,
                                                  const Range& range) {
  long long whole = 0;
  double value = 0;
  if (node.IsScalar() && YAML::convert<long long>::decode(node, whole)) {
    value = static_cast<double>(whole);  // also 0x1F and the like
  } else if (!node.IsScalar() || !YAML::convert<double>::decode(node, value) ||
             !std::isfinite(value) || value != std::floor(value) || std::abs(value) > 1e15) {
    problem(node, node.IsScalar()
                      ? fmt::format("{} must be a whole number, not '{}'", path, node.Scalar())
                      : path + " must be a whole number");
    return std::nullopt;
  }
  if (!in_range(node, path, value, range)) return std::nullopt;
  return static_cast<long long>(value);
}

std::optional<bool> YamlReader::boolean(const YAML::Node& node, const std::string& path) {
  bool value = false;
  if (node.IsScalar() && YAML::convert<bool>::decode(node, value)) return value;
  problem(node, node.IsScalar()
                    ? fmt::format("{} must be true or false, not '{}'", path, node.Scalar())
                    : path + " must be true or false");
  return std::nullopt;
}

std::optional<std::string> YamlReader::text(const YAML::Node& node, const std::string& path) {
  if (node.IsScalar() && !node.Scalar().empty()) return node.Scalar();
  problem(node, path + " must be a non-empty text");
  return std::nullopt;
}

bool YamlReader::in_range(const YAML::Node& node, const std::string& path, double value,
                          const Range& range) {
  if (value >= range.low && value <= range.high) return true;
  std::string message =
      fmt::format("{} = {} is outside {} .. {}", path, with_unit(node.Scalar(), range.unit),
                  range.low, with_unit(fmt::format("{}", range.high), range.unit));
  if (!range.source.empty()) message += fmt::format(" ({})", range.source);
  problem(node, std::move(message));
  return false;
}

void YamlReader::not_one_of(const YAML::Node& node, const std::string& path,
                            const std::vector<std::string_view>& names) {
  if (node.IsScalar())
    problem(node, fmt::format("{} must be {}, not '{}'", path, one_of_text(names), node.Scalar()));
  else
    problem(node, fmt::format("{} must be {}", path, one_of_text(names)));
}

bool YamlReader::read(const YAML::Node& map, std::string_view key, const std::string& path,
                      double& out, const Range& range, Need need) {
  const YAML::Node node = field(map, key, path, need);
  if (!node) return false;
  const std::optional<double> value = number(node, join(path, key), range);
  if (value) out = *value;
  return value.has_value();
}

bool YamlReader::read(const YAML::Node& map, std::string_view key, const std::string& path,
                      int& out, const Range& range, Need need) {
  const YAML::Node node = field(map, key, path, need);
  if (!node) return false;
  const std::optional<long long> value = whole_number(node, join(path, key), range);
  if (value) out = static_cast<int>(*value);
  return value.has_value();
}

bool YamlReader::read(const YAML::Node& map, std::string_view key, const std::string& path,
                      std::optional<double>& out, const Range& range, Need need) {
  double value = 0;
  if (!read(map, key, path, value, range, need)) return false;
  out = value;
  return true;
}

bool YamlReader::read(const YAML::Node& map, std::string_view key, const std::string& path,
                      std::optional<bool>& out, Need need) {
  bool value = false;
  if (!read(map, key, path, value, need)) return false;
  out = value;
  return true;
}

bool YamlReader::read(const YAML::Node& map, std::string_view key, const std::string& path,
                      bool& out, Need need) {
  const YAML::Node node = field(map, key, path, need);
  if (!node) return false;
  const std::optional<bool> value = boolean(node, join(path, key));
  if (value) out = *value;
  return value.has_value();
}

bool YamlReader::read(const YAML::Node& map, std::string_view key, const std::string& path,
                      std::string& out, Need need) {
  const YAML::Node node = field(map, key, path, need);
  if (!node) return false;
  const std::optional<std::string> value = text(node, join(path, key));
  if (value) out = *value;
  return value.has_value();
}

}  // namespace hilt::yaml_reader
