#include "procedures/step_parsers.hpp"

#include <fmt/format.h>

#include <array>
#include <string_view>

#include "procedures/limit_parser.hpp"
#include "procedures/measurement_names.hpp"
#include "rins_io/messages.hpp"
#include "turntable/register_map.hpp"

namespace hilt::procedures {

using yaml_reader::Need;
using yaml_reader::Range;
using yaml_reader::YamlReader;
namespace {

// What a step parser gets: the step's type key (step-level problems are reported there), its
// fields, its path in messages ("steps[2] (scheme)") and the station's limits.
struct StepInput {
  YamlReader& reader;
  const YAML::Node& key;
  const YAML::Node& body;
  const std::string& path;
  const turntable::StationLimits& limits;
};

// The ICD's SET_SCHEME ranges.
constexpr Range kInnerRate{rins_io::kMinInnerRateDps, rins_io::kMaxInnerRateDps, "deg/s",
                           "ICD SET_SCHEME"};
constexpr Range kCycles{rins_io::kMinInnerCycles, rins_io::kMaxInnerCycles, "", "ICD SET_SCHEME"};
constexpr Range kOuterRate{rins_io::kMinOuterRateDps, rins_io::kMaxOuterRateDps, "deg/s",
                           "ICD SET_SCHEME"};
constexpr Range kOuterAngle{rins_io::kMinOuterAngleDeg, rins_io::kMaxOuterAngleDeg, "deg",
                            "ICD SET_SCHEME"};
constexpr Range kSettle{0, 3600, "s"};

std::vector<std::string> scheme_fields(std::vector<std::string> more) {
  for (const char* key : {"inner_rate_dps", "inner_rates_dps", "cycles", "outer_rate_dps",
                          "outer_angle_deg", "rest_s", "target_stderr", "max_cycles", "retry"})
    more.emplace_back(key);
  return more;
}

// The estimates a precision-targeted scheme may aim at, and the standard errors accepted.
struct TargetInfo {
  const MeasurementInfo& measurement;
  Range range;
};
const std::array<TargetInfo, 3> kTargets = {{{measurement::kDtGe, {1e-9, 1e-2, "s"}},
                                             {measurement::kDtGa, {1e-9, 1e-2, "s"}},
                                             {measurement::kHysteresis, {1e-9, 1.0, "deg"}}}};

// target_stderr: {dt_ge_s: 0.5e-6, ...} and max_cycles, which go together; `cycles` does not
// (a targeted scheme runs one cycle per block).
void parse_targets(YamlReader& r, const YAML::Node& map, const std::string& path, SchemeParams& s) {
  const YAML::Node targets = r.field(map, "target_stderr", path, Need::kOptional);
  const YAML::Node max = r.field(map, "max_cycles", path, Need::kOptional);
  if (!targets) {
    if (max) r.problem(max, path + ".max_cycles goes with target_stderr (a targeted scheme)");
    return;
  }
  const std::string where = YamlReader::join(path, "target_stderr");
  std::vector<std::string> known;
  for (const TargetInfo& t : kTargets) known.emplace_back(t.measurement.name);
  if (!r.mapping(targets, where, known)) return;
  if (targets.IsNull() || targets.size() == 0)
    r.problem(targets,
              where + " needs at least one of " + fmt::format("{}", fmt::join(known, ", ")));
  for (const TargetInfo& t : kTargets) {
    double value = 0;
    const YAML::Node node =
        targets.IsMap() ? targets[std::string(t.measurement.name)] : YAML::Node();
    if (r.read(targets, t.measurement.name, where, value, t.range))
      s.target_stderr.push_back({std::string(t.measurement.name), value, YamlReader::pos(node)});
  }
  if (map["cycles"])
    r.problem(map["cycles"], path + ": cycles and target_stderr exclude each other (a targeted " +
                                 "scheme runs blocks of one cycle, up to max_cycles)");
  r.read(map, "max_cycles", path, s.max_cycles, kCycles, Need::kRequired);
}

void parse_inner_rates(YamlReader& r, const YAML::Node& map, const std::string& path,
                       SchemeParams& s) {
  const YAML::Node one = r.field(map, "inner_rate_dps", path, Need::kOptional);
  const YAML::Node list = r.field(map, "inner_rates_dps", path, Need::kOptional);
  if (one && list) r.problem(one, path + ": give inner_rate_dps or inner_rates_dps, not both");
  if (one) {
    s.inner_rates_dps.clear();
    double rate = 0;
    if (r.read(map, "inner_rate_dps", path, rate, kInnerRate)) s.inner_rates_dps.push_back(rate);
  } else if (list) {
    s.inner_rates_dps.clear();
    if (!list.IsSequence() || list.size() == 0) {
      r.problem(list, path + ".inner_rates_dps must be a non-empty list of rates in deg/s");
      return;
    }
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string item = fmt::format("{}.inner_rates_dps[{}]", path, i);
      if (const std::optional<double> rate = r.number(list[i], item, kInnerRate))
        s.inner_rates_dps.push_back(*rate);
    }
  }
}

// retry: {attempts: 2, on: [unit_link_lost, unit_restart]}
void parse_retry(YamlReader& r, const YAML::Node& map, const std::string& path, SchemeParams& s) {
  const YAML::Node node = r.field(map, "retry", path, Need::kOptional);
  if (!node) return;
  const std::string where = YamlReader::join(path, "retry");
  if (!r.mapping(node, where, {"attempts", "on"})) return;
  r.read(node, "attempts", where, s.retry.attempts, {2, 10}, Need::kRequired);
  const YAML::Node on = r.field(node, "on", where, Need::kRequired);
  if (!on) return;
  const std::string known = fmt::format("{}, {}", kRetryUnitLinkLost, kRetryUnitRestart);
  if (!on.IsSequence() || on.size() == 0) {
    r.problem(on, where + ".on must be a non-empty list of reasons (" + known + ")");
    return;
  }
  for (std::size_t i = 0; i < on.size(); ++i) {
    const std::string reason = on[i].IsScalar() ? on[i].Scalar() : std::string();
    if (reason != kRetryUnitLinkLost && reason != kRetryUnitRestart) {
      r.problem(on[i], fmt::format("{}.on[{}]: '{}' is not a reason to retry (known: {}; a failed "
                                   "limit, a turntable fault or an abort is never retried)",
                                   where, i, reason, known));
      continue;
    }
    if (!s.retry.retries(reason)) s.retry.on.push_back(reason);
  }
}

// The SET_SCHEME fields shared by scheme and verify steps.
void parse_scheme_fields(YamlReader& r, const YAML::Node& map, const std::string& path,
                         SchemeParams& s) {
  parse_inner_rates(r, map, path, s);
  r.read(map, "cycles", path, s.cycles, kCycles);
  r.read(map, "outer_rate_dps", path, s.outer_rate_dps, kOuterRate);
  r.read(map, "outer_angle_deg", path, s.outer_angle_deg, kOuterAngle);
  r.read(map, "rest_s", path, s.rest_s, kSettle);
  parse_targets(r, map, path, s);
  parse_retry(r, map, path, s);
}

std::string describe_scheme(const SchemeParams& s) {
  if (s.targeted())
    return fmt::format("scheme {} deg/s, targeted, up to {} cycles",
                       fmt::join(s.inner_rates_dps, "/"), s.max_cycles);
  return fmt::format("scheme {} deg/s x{}", fmt::join(s.inner_rates_dps, "/"), s.cycles);
}

// A turntable move's rate and acceleration against every axis's station limit.
void check_table_motion(const StepInput& in, double rate_dps, double accel_dps2) {
  const auto check = [&](std::string_view key, double value, std::string_view unit,
                         double turntable::AxisLimits::*limit) {
    for (int k = 0; k < turntable::kAxisCount; ++k) {
      const double allowed = in.limits.axes[static_cast<std::size_t>(k)].*limit;
      if (value <= allowed) continue;
      const YAML::Node at = in.body[std::string(key)];
      in.reader.problem(
          at ? at : in.body,
          fmt::format("{}.{} = {} {} exceeds the station's {}-axis limit of {} {}", in.path, key,
                      value, unit, turntable::axis_name(static_cast<turntable::Axis>(k)), allowed,
                      unit));
      return;
    }
  };
  check("max_rate_dps", rate_dps, "deg/s", &turntable::AxisLimits::max_rate_dps);
  check("accel_dps2", accel_dps2, "deg/s^2", &turntable::AxisLimits::max_accel_dps2);
}

void parse_attitude(const StepInput& in, Step& step) {
  YamlReader& r = in.reader;
  const YAML::Node& body = in.body;
  r.mapping(body, in.path,
            {"name", "enu", "heading_deg", "pitch_deg", "roll_deg", "max_rate_dps", "accel_dps2",
             "settle_s", "tolerance_deg", "timeout_s"});
  AttitudeStep a;
  std::optional<bool> enu;
  r.read(body, "enu", in.path, enu);
  const bool angles = body["heading_deg"] || body["pitch_deg"] || body["roll_deg"];
  if (enu && *enu && angles)
    r.problem(body["enu"], in.path + ": enu: true and angles are exclusive");
  if (!angles && !body["enu"])
    r.problem(in.key, in.path + " needs 'enu: true' or heading_deg/pitch_deg/roll_deg");
  r.read(body, "heading_deg", in.path, a.heading_deg, {-360, 360, "deg"});
  r.read(body, "pitch_deg", in.path, a.pitch_deg, {-90, 90, "deg"});
  r.read(body, "roll_deg", in.path, a.roll_deg, {-180, 180, "deg"});
  r.read(body, "max_rate_dps", in.path, a.max_rate_dps, {0.01, 1e4, "deg/s"});
  r.read(body, "accel_dps2", in.path, a.accel_dps2, {0.01, 1e5, "deg/s^2"});
  r.read(body, "settle_s", in.path, a.settle_s, kSettle);
  r.read(body, "tolerance_deg", in.path, a.tolerance_deg, {1e-6, 10, "deg"});
  r.read(body, "timeout_s", in.path, a.timeout_s, {1, 3600, "s"});
  check_table_motion(in, a.max_rate_dps, a.accel_dps2);
  if (step.name.empty())
    step.name = enu && *enu
                    ? "attitude ENU"
                    : fmt::format("attitude {}/{}/{}", a.heading_deg, a.pitch_deg, a.roll_deg);
  step.params = a;
}

void parse_nav_reset(const StepInput& in, Step& step) {
  in.reader.mapping(in.body, in.path, {"name", "lat_deg", "lon_deg", "height_m", "settle_s"});
  NavResetStep n;
  in.reader.read(in.body, "lat_deg", in.path, n.lat_deg, {-90, 90, "deg"});
  in.reader.read(in.body, "lon_deg", in.path, n.lon_deg, {-180, 360, "deg"});
  in.reader.read(in.body, "height_m", in.path, n.height_m, {-1000, 10000, "m"});
  in.reader.read(in.body, "settle_s", in.path, n.settle_s, kSettle);
  if (step.name.empty()) step.name = "navigation reset";
  step.params = n;
}

void parse_scheme(const StepInput& in, Step& step) {
  in.reader.mapping(in.body, in.path, scheme_fields({"name"}));
  SchemeStep s;
  parse_scheme_fields(in.reader, in.body, in.path, s.scheme);
  if (step.name.empty()) step.name = describe_scheme(s.scheme);
  step.params = s;
}

void parse_estimate(const StepInput& in, Step& step) {
  in.reader.mapping(in.body, in.path, {"name", "limits"});
  EstimateStep e;
  e.limits = parse_limits(in.reader, in.body, in.path);
  if (step.name.empty()) step.name = "estimate";
  step.params = e;
}

void parse_compensate(const StepInput& in, Step& step) {
  in.reader.mapping(in.body, in.path, {"name"});
  if (step.name.empty()) step.name = "compensate";
  step.params = CompensateStep{};
}

void parse_verify(const StepInput& in, Step& step) {
  in.reader.mapping(in.body, in.path, scheme_fields({"name", "limits"}));
  VerifyStep v;
  v.scheme.cycles = 1;
  parse_scheme_fields(in.reader, in.body, in.path, v.scheme);
  v.limits = parse_limits(in.reader, in.body, in.path);
  if (step.name.empty()) step.name = "verify (" + describe_scheme(v.scheme) + ")";
  step.params = v;
}

void parse_wait(const StepInput& in, Step& step) {
  in.reader.mapping(in.body, in.path, {"name", "duration_s"});
  WaitStep w;
  in.reader.read(in.body, "duration_s", in.path, w.duration_s, {0, 86400, "s"}, Need::kRequired);
  if (step.name.empty()) step.name = "wait";
  step.params = w;
}

void parse_prompt(const StepInput& in, Step& step) {
  in.reader.mapping(in.body, in.path, {"name", "message"});
  PromptStep p;
  in.reader.read(in.body, "message", in.path, p.message, Need::kRequired);
  if (step.name.empty()) step.name = "prompt";
  step.params = p;
}

struct StepParser {
  std::string_view type;
  void (*parse)(const StepInput&, Step&);
};

// In alphabetical order: the order messages list them in.
constexpr std::array<StepParser, 8> kStepParsers = {{{"attitude", parse_attitude},
                                                     {"compensate", parse_compensate},
                                                     {"estimate", parse_estimate},
                                                     {"nav_reset", parse_nav_reset},
                                                     {"prompt", parse_prompt},
                                                     {"scheme", parse_scheme},
                                                     {"verify", parse_verify},
                                                     {"wait", parse_wait}}};

const StepParser* find_parser(std::string_view type) {
  for (const StepParser& p : kStepParsers)
    if (p.type == type) return &p;
  return nullptr;
}

}  // namespace

std::optional<Step> parse_step(YamlReader& r, const YAML::Node& item, std::size_t index,
                               const turntable::StationLimits& limits) {
  const std::string where = fmt::format("steps[{}]", index);
  if (!item.IsMap() || item.size() != 1) {
    r.problem(item, where +
                        " must be a mapping with exactly one step type as key, e.g. '- wait: "
                        "{duration_s: 10}'");
    return std::nullopt;
  }
  const auto kv = *item.begin();
  Step step;
  step.type = kv.first.Scalar();
  step.pos = YamlReader::pos(kv.first);
  const StepParser* parser = find_parser(step.type);
  if (!parser) {
    std::vector<std::string_view> known;
    for (const StepParser& p : kStepParsers) known.push_back(p.type);
    r.problem(kv.first,
              fmt::format("unknown step type '{}' (known: {})", step.type, fmt::join(known, ", ")));
    return std::nullopt;
  }
  const std::string path = fmt::format("{} ({})", where, step.type);
  // "- compensate:" (null) has no fields: the same as "- compensate: {}".
  const YAML::Node body = kv.second;
  r.note_key(kv.first, body);
  if (!body.IsMap() && !body.IsNull()) {
    r.problem(kv.second, path + " must be a mapping of fields");
    return std::nullopt;
  }
  r.read(body, "name", path, step.name);
  parser->parse(StepInput{r, kv.first, body, path, limits}, step);
  return step;
}

}  // namespace hilt::procedures
