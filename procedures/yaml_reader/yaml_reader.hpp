#pragma once
// The one reader of YAML input files (procedure files and station files): known
// keys, required fields, typed values with their ranges. Every problem is recorded with its
// FILE:LINE:COL (core/diagnostics.hpp) and reading carries on, so the user sees all of them at
// once, worded one way in every file:
//   unknown field 'prot' in turntable (known: host, map, port, ...)   at the key
//   duplicate field 'station' in the station file                     at the second key
//   turntable needs the field 'host'                                  at the mapping
//   turntable.port must be a whole number, not 'fifteen'              at the value
//   site.latitude_deg = 95 deg is outside -90 .. 90 deg               at the value
//   turntable.type must be simulated, modbus_tcp or modbus_rtu, not 'modbus_udp'
// A path names a field from the document's root ("turntable.map.axes.outer"); "" is the document.
// yaml-cpp stays inside procedures/ and harness/station/ (design rule); this is their one reader.
#include <yaml-cpp/yaml.h>

#include <array>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/diagnostics.hpp"

namespace hilt::yaml_reader {

// Accepted values, inclusive; the unit and the source of the range appear in messages.
struct Range {
  double low = 0;
  double high = 0;
  std::string_view unit = {};    // "deg/s"
  std::string_view source = {};  // "ICD SET_SCHEME": "... is outside 0.1 .. 60 deg/s (ICD ...)"
};

// The whole text of an input file; InputError "FILE: cannot open WHAT" (or read) when it cannot.
std::string read_input_file(const std::filesystem::path& path, std::string_view what);

// Any finite number.
inline constexpr Range kAnyNumber{-std::numeric_limits<double>::infinity(),
                                  std::numeric_limits<double>::infinity()};

enum class Need { kOptional, kRequired };

// One spelling of an enumerated value.
template <class T>
struct Choice {
  std::string_view name;
  T value;
};

class YamlReader {
 public:
  // `source` names the file in messages; `document` names its root ("the procedure").
  YamlReader(std::string source, std::string document);

  // The parsed text, or nullopt after recording the syntax error at its position.
  std::optional<YAML::Node> load(std::string_view text);

  // At the node; at its key for an empty value ("key:" and nothing), which yaml-cpp places where
  // the next token starts, once the key is known (field() and note_key() make it known).
  void problem(const YAML::Node& at, std::string message);
  void problem_at(SourcePos pos, std::string message);
  static SourcePos pos(const YAML::Node& node);
  std::size_t problem_count() const noexcept { return diagnostics_.size(); }
  // Throws InputFileError with every problem recorded; returns when there is none.
  void throw_if_problems() const { diagnostics_.throw_if_any(); }

  // "a.b" from "a" and "b"; "b" from "" and "b".
  static std::string join(const std::string& path, std::string_view key);
  // The path as messages name it: the document's name for "".
  std::string describe(const std::string& path) const;

  // A mapping whose keys are all `known`, each once. False (recorded) when it is not a mapping.
  // A null node ("key:" and nothing) is a mapping without fields.
  bool mapping(const YAML::Node& node, const std::string& path,
               const std::vector<std::string>& known);
  // The field `key` of `map`, or an undefined node; a missing required field is recorded.
  YAML::Node field(const YAML::Node& map, std::string_view key, const std::string& path, Need need);
  // Problems at an empty `value` are reported at its `key`.
  void note_key(const YAML::Node& key, const YAML::Node& value);

  // Values: nullopt after recording why. `path` names the value itself.
  std::optional<double> number(const YAML::Node& node, const std::string& path, const Range& range);
  std::optional<long long> whole_number(const YAML::Node& node, const std::string& path,
                                        const Range& range);
  std::optional<bool> boolean(const YAML::Node& node, const std::string& path);
  std::optional<std::string> text(const YAML::Node& node, const std::string& path);
  template <class T, std::size_t N>
  std::optional<T> choice(const YAML::Node& node, const std::string& path,
                          const std::array<Choice<T>, N>& choices);

  // Fields of the mapping at `path`: `out` is assigned when the field is present and valid
  // (returns true); else it keeps its value (a default), and a missing required field is recorded.
  bool read(const YAML::Node& map, std::string_view key, const std::string& path, double& out,
            const Range& range, Need need = Need::kOptional);
  bool read(const YAML::Node& map, std::string_view key, const std::string& path, int& out,
            const Range& range, Need need = Need::kOptional);
  bool read(const YAML::Node& map, std::string_view key, const std::string& path,
            std::optional<double>& out, const Range& range, Need need = Need::kOptional);
  bool read(const YAML::Node& map, std::string_view key, const std::string& path, bool& out,
            Need need = Need::kOptional);
  bool read(const YAML::Node& map, std::string_view key, const std::string& path,
            std::optional<bool>& out, Need need = Need::kOptional);
  bool read(const YAML::Node& map, std::string_view key, const std::string& path, std::string& out,
            Need need = Need::kOptional);
  template <class T, std::size_t N>
  bool read(const YAML::Node& map, std::string_view key, const std::string& path, T& out,
            const std::array<Choice<T>, N>& choices, Need need = Need::kOptional);

 private:
  // Records "PATH = VALUE is outside LOW .. HIGH" unless `value` is in the range.
  bool in_range(const YAML::Node& node, const std::string& path, double value, const Range& range);
  // "must be a, b or c, not 'x'" for a scalar that names none of `names`.
  void not_one_of(const YAML::Node& node, const std::string& path,
                  const std::vector<std::string_view>& names);

  Diagnostics diagnostics_;
  std::string document_;
  std::vector<std::pair<YAML::Node, SourcePos>> empty_value_keys_;  // see note_key()
};

template <class T, std::size_t N>
std::optional<T> YamlReader::choice(const YAML::Node& node, const std::string& path,
                                    const std::array<Choice<T>, N>& choices) {
  if (node.IsScalar())
    for (const Choice<T>& c : choices)
      if (node.Scalar() == c.name) return c.value;
  std::vector<std::string_view> names;
  for (const Choice<T>& c : choices) names.push_back(c.name);
  not_one_of(node, path, names);
  return std::nullopt;
}

template <class T, std::size_t N>
bool YamlReader::read(const YAML::Node& map, std::string_view key, const std::string& path, T& out,
                      const std::array<Choice<T>, N>& choices, Need need) {
  const YAML::Node node = field(map, key, path, need);
  if (!node) return false;
  const std::optional<T> value = choice(node, join(path, key), choices);
  if (value) out = *value;
  return value.has_value();
}

}  // namespace hilt::yaml_reader
