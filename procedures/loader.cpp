#include "procedures/loader.hpp"

#include <fmt/format.h>

#include "core/sha256.hpp"
#include "procedures/builtin_procedures.hpp"
#include "procedures/step_parsers.hpp"
#include "procedures/yaml_reader/yaml_reader.hpp"

namespace hilt::procedures {

using yaml_reader::Need;
using yaml_reader::read_input_file;
using yaml_reader::YamlReader;
namespace {

// The order a procedure's steps depend on: an estimate analyses what a scheme captured, a
// compensation applies an estimate, a verification checks a compensation. A precision-targeted
// scheme judges its targets on the estimate of its capture phase, so it is the only scheme there;
// so is a scheme with a retry policy, whose retried attempt captures the phase anew.
void check_step_order(YamlReader& r, const std::vector<Step>& steps) {
  bool have_estimate = false, have_compensate = false, captured = false, captured_targeted = false;
  bool captured_retry = false;
  for (const Step& step : steps) {
    if (const auto* s = std::get_if<SchemeStep>(&step.params)) {
      if (captured && (captured_targeted || s->scheme.targeted()))
        r.problem_at(step.pos,
                     "a precision-targeted scheme must be the only scheme before its estimate step "
                     "(its targets are judged on that capture)");
      else if (captured && (captured_retry || s->scheme.retry.attempts > 1))
        r.problem_at(step.pos,
                     "a scheme with a retry policy must be the only scheme before its estimate "
                     "step (a retried attempt captures the phase anew)");
      captured = true;
      captured_targeted = captured_targeted || s->scheme.targeted();
      captured_retry = captured_retry || s->scheme.retry.attempts > 1;
    }
    if (step.type == "estimate") {
      if (!captured)
        r.problem_at(step.pos,
                     "estimate needs a scheme step before it (nothing captured to analyse)");
      have_estimate = true;
      captured = captured_targeted = captured_retry = false;
    }
    if (step.type == "compensate") {
      if (!have_estimate)
        r.problem_at(step.pos,
                     "compensate needs an estimate step before it (nothing to compensate yet)");
      if (captured)
        r.problem_at(step.pos, "compensate follows a scheme that no estimate step has analysed");
      have_compensate = true;
    }
    if (step.type == "verify" && !have_compensate)
      r.problem_at(step.pos, "verify needs a compensate step before it");
    if (const auto* v = std::get_if<VerifyStep>(&step.params);
        v && v->scheme.targeted() && captured)
      r.problem_at(step.pos,
                   "a precision-targeted verify must not follow a scheme no estimate step has "
                   "analysed (its targets are judged on its own capture)");
    if (const auto* v = std::get_if<VerifyStep>(&step.params);
        v && v->scheme.retry.attempts > 1 && captured)
      r.problem_at(step.pos,
                   "a verify with a retry policy must not follow a scheme no estimate step has "
                   "analysed (a retried attempt captures the phase anew)");
    if (step.type == "verify") captured = captured_targeted = captured_retry = false;
  }
}

std::vector<Step> parse_steps(YamlReader& r, const YAML::Node& root,
                              const turntable::StationLimits& limits) {
  std::vector<Step> steps;
  const YAML::Node list = r.field(root, "steps", "", Need::kRequired);
  if (!list) return steps;
  if (!list.IsSequence() || list.size() == 0) {
    r.problem(list, "steps must be a non-empty list");
    return steps;
  }
  for (std::size_t i = 0; i < list.size(); ++i)
    if (std::optional<Step> step = parse_step(r, list[i], i, limits))
      steps.push_back(std::move(*step));
  return steps;
}

}  // namespace

Procedure parse_procedure(std::string_view text, const std::string& source,
                          const turntable::StationLimits& limits) {
  YamlReader r(source, "the procedure");
  const std::optional<YAML::Node> root = r.load(text);
  if (root && !root->IsMap())
    r.problem_at({1, 1}, "a procedure file is a mapping with procedure, version and steps");
  r.throw_if_problems();  // nothing more to check without a mapping

  Procedure procedure;
  procedure.source = source;
  procedure.text = std::string(text);
  procedure.sha256 = sha256_hex(procedure.text);
  r.mapping(*root, "", {"procedure", "version", "description", "steps"});
  r.read(*root, "procedure", "", procedure.name, Need::kRequired);
  r.read(*root, "version", "", procedure.version, Need::kRequired);
  r.read(*root, "description", "", procedure.description);
  procedure.steps = parse_steps(r, *root, limits);
  check_step_order(r, procedure.steps);
  r.throw_if_problems();
  return procedure;
}

Procedure load_procedure(const std::filesystem::path& path,
                         const turntable::StationLimits& limits) {
  return parse_procedure(read_input_file(path, "procedure file"), path.string(), limits);
}

std::vector<std::string> builtin_procedure_names() {
  std::vector<std::string> names;
  for (const BuiltinProcedure& b : builtin_procedures()) names.emplace_back(b.name);
  return names;
}

std::string_view builtin_procedure_text(std::string_view name) {
  for (const BuiltinProcedure& b : builtin_procedures())
    if (b.name == name) return b.text;
  throw hilt::InputError(
      fmt::format("no procedure file '{}' and no built-in procedure of that name (built-in: {})",
                  name, fmt::join(builtin_procedure_names(), ", ")));
}

Procedure resolve_procedure(const std::string& path_or_name,
                            const turntable::StationLimits& limits) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(path_or_name, ec))
    return load_procedure(path_or_name, limits);
  const std::string_view text = builtin_procedure_text(path_or_name);
  return parse_procedure(text, "built-in:" + path_or_name, limits);
}

}  // namespace hilt::procedures
