#include "procedures/loader.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "core/sha256.hpp"
#include "procedures/builtin_procedures.hpp"
#include "procedures/measurements.hpp"
#include "rins_io/messages.hpp"

namespace hilt::procedures {

namespace {

std::string join_lines(const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& line : lines) {
    if (!out.empty()) out += '\n';
    out += line;
  }
  return out;
}

constexpr std::array<const char*, 3> kAxisNames = {"outer", "middle", "inner"};

// Collects problems with their positions; parsing goes on after a problem so the user sees all.
class Validator {
 public:
  Validator(std::string source, const RigLimits& limits)
      : source_(std::move(source)), limits_(limits) {}

  void problem(const YAML::Node& node, const std::string& message) {
    const YAML::Mark mark = node.Mark();
    problem_at(mark.line + 1, mark.column + 1, message);
  }
  void problem_at(int line, int column, const std::string& message) {
    std::ostringstream out;
    out << source_ << ':' << line << ':' << column << ": " << message;
    problems_.push_back(out.str());
  }
  const std::vector<std::string>& problems() const { return problems_; }
  const RigLimits& limits() const { return limits_; }

  static SourcePos pos(const YAML::Node& node) {
    const YAML::Mark mark = node.Mark();
    return {mark.line + 1, mark.column + 1};
  }

  // Checks that `map` is a mapping whose keys are all in `allowed`.
  bool check_keys(const YAML::Node& map, const std::string& what,
                  const std::set<std::string>& allowed) {
    if (!map.IsMap()) {
      problem(map, what + " must be a mapping of fields");
      return false;
    }
    for (const auto& kv : map) {
      const std::string key = kv.first.Scalar();
      if (!allowed.count(key)) {
        std::string list;
        for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
        problem(kv.first, "unknown field '" + key + "' in " + what + " (known: " + list + ")");
      }
    }
    return true;
  }

  std::optional<double> number(const YAML::Node& map, const std::string& key,
                               const std::string& what) {
    const YAML::Node node = map[key];
    if (!node) return std::nullopt;
    if (!node.IsScalar()) {
      problem(node, what + "." + key + " must be a number");
      return std::nullopt;
    }
    double value = 0;
    if (!YAML::convert<double>::decode(node, value) || !std::isfinite(value)) {
      problem(node, what + "." + key + " must be a number, not '" + node.Scalar() + "'");
      return std::nullopt;
    }
    return value;
  }

  // A number within [low, high] (inclusive); out-of-range values are reported with the range.
  void number_in(const YAML::Node& map, const std::string& key, const std::string& what,
                 double& out, double low, double high, const std::string& unit,
                 bool required = false) {
    const std::optional<double> value = number(map, key, what);
    if (!value) {
      if (required && !map[key]) problem(map, what + " needs the field '" + key + "'");
      return;
    }
    if (*value < low || *value > high) {
      const std::string u = unit.empty() ? "" : " " + unit;
      std::ostringstream msg;
      msg << what << "." << key << " = " << *value << u << " is outside " << low << " .. " << high
          << u;
      problem(map[key], msg.str());
      return;
    }
    out = *value;
  }

  std::optional<bool> boolean(const YAML::Node& map, const std::string& key,
                              const std::string& what) {
    const YAML::Node node = map[key];
    if (!node) return std::nullopt;
    bool value = false;
    if (!node.IsScalar() || !YAML::convert<bool>::decode(node, value)) {
      problem(node, what + "." + key + " must be true or false");
      return std::nullopt;
    }
    return value;
  }

  std::optional<std::string> string(const YAML::Node& map, const std::string& key,
                                    const std::string& what, bool required = false) {
    const YAML::Node node = map[key];
    if (!node) {
      if (required) problem(map, what + " needs the field '" + key + "'");
      return std::nullopt;
    }
    if (!node.IsScalar() || node.Scalar().empty()) {
      problem(node, what + "." + key + " must be a non-empty text");
      return std::nullopt;
    }
    return node.Scalar();
  }

  // Rate and acceleration of a turntable move against every axis's station limit.
  void check_table_motion(const YAML::Node& map, const std::string& what, double rate_dps,
                          double accel_dps2) {
    for (int axis = 0; axis < 3; ++axis) {
      if (rate_dps > limits_.max_rate_dps[axis]) {
        std::ostringstream msg;
        msg << what << ".max_rate_dps = " << rate_dps << " deg/s exceeds the station's "
            << kAxisNames[axis] << "-axis limit of " << limits_.max_rate_dps[axis] << " deg/s";
        problem(map["max_rate_dps"] ? map["max_rate_dps"] : map, msg.str());
        break;
      }
    }
    for (int axis = 0; axis < 3; ++axis) {
      if (accel_dps2 > limits_.max_accel_dps2[axis]) {
        std::ostringstream msg;
        msg << what << ".accel_dps2 = " << accel_dps2 << " deg/s^2 exceeds the station's "
            << kAxisNames[axis] << "-axis limit of " << limits_.max_accel_dps2[axis] << " deg/s^2";
        problem(map["accel_dps2"] ? map["accel_dps2"] : map, msg.str());
        break;
      }
    }
  }

 private:
  std::string source_;
  RigLimits limits_;
  std::vector<std::string> problems_;
};

const std::set<std::string> kSchemeKeys = {"inner_rate_dps", "inner_rates_dps", "cycles",
                                           "outer_rate_dps", "outer_angle_deg", "rest_s"};

std::set<std::string> with(std::set<std::string> keys, std::initializer_list<const char*> more) {
  for (const char* k : more) keys.insert(k);
  return keys;
}

void parse_scheme(Validator& v, const YAML::Node& map, const std::string& what, SchemeParams& s) {
  const YAML::Node one = map["inner_rate_dps"];
  const YAML::Node list = map["inner_rates_dps"];
  if (one && list) v.problem(one, what + ": give inner_rate_dps or inner_rates_dps, not both");
  if (one) {
    s.inner_rates_dps.clear();
    double rate = 0;
    v.number_in(map, "inner_rate_dps", what, rate, rins::kMinInnerRateDps, rins::kMaxInnerRateDps,
                "deg/s");
    if (rate > 0) s.inner_rates_dps.push_back(rate);
  } else if (list) {
    s.inner_rates_dps.clear();
    if (!list.IsSequence() || list.size() == 0) {
      v.problem(list, what + ".inner_rates_dps must be a non-empty list of rates in deg/s");
    } else {
      for (std::size_t i = 0; i < list.size(); ++i) {
        double rate = 0;
        YAML::Node item = list[i];
        if (!item.IsScalar() || !YAML::convert<double>::decode(item, rate)) {
          v.problem(item, what + ".inner_rates_dps[" + std::to_string(i) + "] must be a number");
        } else if (rate < rins::kMinInnerRateDps || rate > rins::kMaxInnerRateDps) {
          std::ostringstream msg;
          msg << what << ".inner_rates_dps[" << i << "] = " << rate << " deg/s is outside "
              << rins::kMinInnerRateDps << " .. " << rins::kMaxInnerRateDps
              << " deg/s (ICD SET_SCHEME)";
          v.problem(item, msg.str());
        } else {
          s.inner_rates_dps.push_back(rate);
        }
      }
    }
  }
  double cycles = s.cycles;
  v.number_in(map, "cycles", what, cycles, rins::kMinInnerCycles, rins::kMaxInnerCycles, "");
  if (cycles != std::floor(cycles))
    v.problem(map["cycles"], what + ".cycles must be a whole number");
  s.cycles = static_cast<int>(cycles);
  v.number_in(map, "outer_rate_dps", what, s.outer_rate_dps, rins::kMinOuterRateDps,
              rins::kMaxOuterRateDps, "deg/s");
  v.number_in(map, "outer_angle_deg", what, s.outer_angle_deg, rins::kMinOuterAngleDeg,
              rins::kMaxOuterAngleDeg, "deg");
  v.number_in(map, "rest_s", what, s.rest_s, 0, 3600, "s");
}

std::optional<Limit> parse_limit(Validator& v, const YAML::Node& node, const std::string& what,
                                 bool nested) {
  if (!node.IsMap()) {
    v.problem(node, what + " must be a mapping such as {measurement: dt_ge_s, max_abs: 2.0e-3}");
    return std::nullopt;
  }
  Limit limit;
  limit.pos = Validator::pos(node);
  if (node["any_of"]) {
    if (nested) {
      v.problem(node["any_of"], what + ": any_of cannot be nested");
      return std::nullopt;
    }
    v.check_keys(node, what, {"name", "any_of"});
    const std::optional<std::string> name = v.string(node, "name", what, true);
    if (!name) return std::nullopt;
    limit.name = *name;
    const YAML::Node alts = node["any_of"];
    if (!alts.IsSequence() || alts.size() < 2) {
      v.problem(alts, what + ".any_of must be a list of at least two limits");
      return std::nullopt;
    }
    for (std::size_t i = 0; i < alts.size(); ++i) {
      if (auto alt = parse_limit(v, alts[i], what + ".any_of[" + std::to_string(i) + "]", true))
        limit.any_of.push_back(*alt);
    }
    return limit;
  }
  v.check_keys(node, what, {"measurement", "low", "high", "max_abs", "expected"});
  const std::optional<std::string> name = v.string(node, "measurement", what, true);
  if (!name) return std::nullopt;
  limit.name = *name;
  const MeasurementInfo* info = find_limitable_measurement(*name);
  if (!info) {
    v.problem(node["measurement"],
              what + ": unknown measurement '" + *name + "' (see docs/procedures.md for the list)");
    return std::nullopt;
  }
  if (info->is_bool) {
    if (node["low"] || node["high"] || node["max_abs"])
      v.problem(node,
                what + ": " + *name + " is true/false: use 'expected: true' or 'expected: false'");
    limit.expected = v.boolean(node, "expected", what);
    if (!limit.expected && !node["expected"])
      v.problem(node, what + ": " + *name + " needs 'expected: true' or 'expected: false'");
    return limit;
  }
  if (node["expected"])
    v.problem(node["expected"], what + ": " + *name + " is a number: use low, high or max_abs");
  limit.low = v.number(node, "low", what);
  limit.high = v.number(node, "high", what);
  if (const std::optional<double> max_abs = v.number(node, "max_abs", what)) {
    if (limit.low || limit.high)
      v.problem(node["max_abs"], what + ": give max_abs or low/high, not both");
    if (*max_abs < 0) v.problem(node["max_abs"], what + ".max_abs must not be negative");
    limit.low = -*max_abs;
    limit.high = *max_abs;
  }
  if (!limit.low && !limit.high && !node["low"] && !node["high"] && !node["max_abs"])
    v.problem(node, what + ": " + *name + " needs low, high or max_abs");
  if (limit.low && limit.high && *limit.low > *limit.high)
    v.problem(node, what + ": low is above high");
  return limit;
}

std::vector<Limit> parse_limits(Validator& v, const YAML::Node& map, const std::string& what) {
  std::vector<Limit> limits;
  const YAML::Node node = map["limits"];
  if (!node) return limits;
  if (!node.IsSequence()) {
    v.problem(node, what + ".limits must be a list");
    return limits;
  }
  for (std::size_t i = 0; i < node.size(); ++i)
    if (auto limit = parse_limit(v, node[i], what + ".limits[" + std::to_string(i) + "]", false))
      limits.push_back(*limit);
  return limits;
}

std::string describe_scheme(const SchemeParams& s) {
  std::ostringstream out;
  out << "scheme ";
  for (std::size_t i = 0; i < s.inner_rates_dps.size(); ++i)
    out << (i ? "/" : "") << s.inner_rates_dps[i];
  out << " deg/s x" << s.cycles;
  return out.str();
}

const std::set<std::string> kStepTypes = {"attitude",   "nav_reset", "scheme", "estimate",
                                          "compensate", "verify",    "wait",   "prompt"};

std::optional<Step> parse_step(Validator& v, const YAML::Node& item, std::size_t index) {
  const std::string where = "steps[" + std::to_string(index) + "]";
  if (!item.IsMap() || item.size() != 1) {
    v.problem(item, where +
                        " must be a mapping with exactly one step type as key, e.g. '- wait: "
                        "{duration_s: 10}'");
    return std::nullopt;
  }
  const auto kv = *item.begin();
  Step step;
  step.type = kv.first.Scalar();
  step.pos = Validator::pos(kv.first);
  if (!kStepTypes.count(step.type)) {
    std::string list;
    for (const std::string& t : kStepTypes) list += (list.empty() ? "" : ", ") + t;
    v.problem(kv.first, "unknown step type '" + step.type + "' (known: " + list + ")");
    return std::nullopt;
  }
  YAML::Node body = kv.second;
  const std::string what = where + " (" + step.type + ")";
  if (body.IsNull()) body = YAML::Node(YAML::NodeType::Map);
  if (!body.IsMap()) {
    v.problem(kv.second, what + " must be a mapping of fields");
    return std::nullopt;
  }
  if (auto name = v.string(body, "name", what)) step.name = *name;

  if (step.type == "attitude") {
    v.check_keys(body, what,
                 {"name", "enu", "heading_deg", "pitch_deg", "roll_deg", "max_rate_dps",
                  "accel_dps2", "settle_s", "tolerance_deg", "timeout_s"});
    AttitudeStep a;
    const std::optional<bool> enu = v.boolean(body, "enu", what);
    const bool angles = body["heading_deg"] || body["pitch_deg"] || body["roll_deg"];
    if (enu && *enu && angles)
      v.problem(body["enu"], what + ": enu: true and angles are exclusive");
    if (!enu && !angles && !body["enu"])
      v.problem(kv.first, what + " needs 'enu: true' or heading_deg/pitch_deg/roll_deg");
    v.number_in(body, "heading_deg", what, a.heading_deg, -360, 360, "deg");
    v.number_in(body, "pitch_deg", what, a.pitch_deg, -90, 90, "deg");
    v.number_in(body, "roll_deg", what, a.roll_deg, -180, 180, "deg");
    v.number_in(body, "max_rate_dps", what, a.max_rate_dps, 0.01, 1e4, "deg/s");
    v.number_in(body, "accel_dps2", what, a.accel_dps2, 0.01, 1e5, "deg/s^2");
    v.number_in(body, "settle_s", what, a.settle_s, 0, 3600, "s");
    v.number_in(body, "tolerance_deg", what, a.tolerance_deg, 1e-6, 10, "deg");
    v.number_in(body, "timeout_s", what, a.timeout_s, 1, 3600, "s");
    v.check_table_motion(body, what, a.max_rate_dps, a.accel_dps2);
    if (step.name.empty()) {
      std::ostringstream n;
      if (enu && *enu)
        n << "attitude ENU";
      else
        n << "attitude " << a.heading_deg << "/" << a.pitch_deg << "/" << a.roll_deg;
      step.name = n.str();
    }
    step.params = a;
  } else if (step.type == "nav_reset") {
    v.check_keys(body, what, {"name", "lat_deg", "lon_deg", "height_m", "settle_s"});
    NavResetStep n;
    double value = 0;
    if (body["lat_deg"]) {
      v.number_in(body, "lat_deg", what, value, -90, 90, "deg");
      n.lat_deg = value;
    }
    if (body["lon_deg"]) {
      v.number_in(body, "lon_deg", what, value, -180, 360, "deg");
      n.lon_deg = value;
    }
    if (body["height_m"]) {
      v.number_in(body, "height_m", what, value, -1000, 10000, "m");
      n.height_m = value;
    }
    v.number_in(body, "settle_s", what, n.settle_s, 0, 3600, "s");
    if (step.name.empty()) step.name = "navigation reset";
    step.params = n;
  } else if (step.type == "scheme") {
    v.check_keys(body, what, with(kSchemeKeys, {"name"}));
    SchemeStep s;
    parse_scheme(v, body, what, s.scheme);
    if (step.name.empty()) step.name = describe_scheme(s.scheme);
    step.params = s;
  } else if (step.type == "estimate") {
    v.check_keys(body, what, {"name", "limits"});
    EstimateStep e;
    e.limits = parse_limits(v, body, what);
    if (step.name.empty()) step.name = "estimate";
    step.params = e;
  } else if (step.type == "compensate") {
    v.check_keys(body, what, {"name"});
    if (step.name.empty()) step.name = "compensate";
    step.params = CompensateStep{};
  } else if (step.type == "verify") {
    v.check_keys(body, what, with(kSchemeKeys, {"name", "limits"}));
    VerifyStep s;
    s.scheme.cycles = 1;
    parse_scheme(v, body, what, s.scheme);
    s.limits = parse_limits(v, body, what);
    if (step.name.empty()) step.name = "verify (" + describe_scheme(s.scheme) + ")";
    step.params = s;
  } else if (step.type == "wait") {
    v.check_keys(body, what, {"name", "duration_s"});
    WaitStep w;
    v.number_in(body, "duration_s", what, w.duration_s, 0, 86400, "s", true);
    if (step.name.empty()) step.name = "wait";
    step.params = w;
  } else if (step.type == "prompt") {
    v.check_keys(body, what, {"name", "message"});
    PromptStep p;
    if (auto message = v.string(body, "message", what, true)) p.message = *message;
    if (step.name.empty()) step.name = "prompt";
    step.params = p;
  }
  return step;
}

}  // namespace

ProcedureError::ProcedureError(std::vector<std::string> problems)
    : hilt::InputError(join_lines(problems)), problems_(std::move(problems)) {}

Procedure parse_procedure(std::string_view text, const std::string& source,
                          const RigLimits& limits) {
  Validator v(source, limits);
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    v.problem_at(e.mark.line + 1, e.mark.column + 1, "YAML syntax: " + e.msg);
    throw ProcedureError(v.problems());
  }
  Procedure procedure;
  procedure.source = source;
  procedure.text = std::string(text);
  procedure.sha256 = sha256_hex(procedure.text);
  if (!root.IsMap()) {
    v.problem_at(1, 1, "a procedure file is a mapping with procedure, version and steps");
    throw ProcedureError(v.problems());
  }
  v.check_keys(root, "the procedure", {"procedure", "version", "description", "steps"});
  if (auto name = v.string(root, "procedure", "the procedure", true)) procedure.name = *name;
  if (auto version = v.string(root, "version", "the procedure", true)) procedure.version = *version;
  if (auto description = v.string(root, "description", "the procedure"))
    procedure.description = *description;
  const YAML::Node steps = root["steps"];
  if (!steps) {
    v.problem_at(1, 1, "the procedure needs the field 'steps'");
  } else if (!steps.IsSequence() || steps.size() == 0) {
    v.problem(steps, "steps must be a non-empty list");
  } else {
    bool have_estimate = false, have_compensate = false, captured = false;
    for (std::size_t i = 0; i < steps.size(); ++i) {
      std::optional<Step> step = parse_step(v, steps[i], i);
      if (!step) continue;
      if (step->type == "scheme") captured = true;
      if (step->type == "estimate") {
        if (!captured)
          v.problem_at(step->pos.line, step->pos.column,
                       "estimate needs a scheme step before it (nothing captured to analyse)");
        have_estimate = true;
        captured = false;
      }
      if (step->type == "compensate") {
        if (!have_estimate)
          v.problem_at(step->pos.line, step->pos.column,
                       "compensate needs an estimate step before it (nothing to compensate yet)");
        have_compensate = true;
      }
      if (step->type == "verify" && !have_compensate)
        v.problem_at(step->pos.line, step->pos.column, "verify needs a compensate step before it");
      if (step->type == "compensate" && captured)
        v.problem_at(step->pos.line, step->pos.column,
                     "compensate follows a scheme that no estimate step has analysed");
      procedure.steps.push_back(std::move(*step));
    }
  }
  if (!v.problems().empty()) throw ProcedureError(v.problems());
  return procedure;
}

Procedure load_procedure(const std::filesystem::path& path, const RigLimits& limits) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw hilt::InputError("cannot open procedure file " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw hilt::InputError("cannot read procedure file " + path.string());
  return parse_procedure(text.str(), path.string(), limits);
}

std::vector<std::string> builtin_procedure_names() {
  std::vector<std::string> names;
  for (const BuiltinProcedure& b : builtin_procedures()) names.emplace_back(b.name);
  return names;
}

std::string_view builtin_procedure_text(std::string_view name) {
  for (const BuiltinProcedure& b : builtin_procedures())
    if (b.name == name) return b.text;
  std::string list;
  for (const std::string& n : builtin_procedure_names()) list += (list.empty() ? "" : ", ") + n;
  throw hilt::InputError("no procedure file '" + std::string(name) +
                         "' and no built-in procedure of that name (built-in: " + list + ")");
}

Procedure resolve_procedure(const std::string& path_or_name, const RigLimits& limits) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(path_or_name, ec))
    return load_procedure(path_or_name, limits);
  const std::string_view text = builtin_procedure_text(path_or_name);
  return parse_procedure(text, "built-in:" + path_or_name, limits);
}

}  // namespace hilt::procedures
