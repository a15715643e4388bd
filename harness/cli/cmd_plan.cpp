// hilt plan PROCEDURE [--station FILE] [--noise-from CAPTURE] [--target NAME=STDERR]... [--json]:
// the rig time of a procedure and, per scheme, estimate and verify step, the standard errors its
// estimates will have and the power of its linearity check, before anything moves
// (procedures/plan.hpp). Exit 0, or 2 on bad input.
#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "estimation/analysis.hpp"
#include "harness/cli/command.hpp"
#include "harness/station/station.hpp"
#include "procedures/loader.hpp"
#include "procedures/measurement_names.hpp"
#include "procedures/plan.hpp"

namespace hilt::cli {
namespace {

using procedures::ProcedurePlan;
using procedures::StderrTarget;
using procedures::StepPlan;

struct PlanArgs {
  std::string procedure = "acceptance";
  std::string station;
  std::string noise_from;
  std::vector<std::string> targets;
  bool json = false;
};

// NAME=STDERR, NAME one of the measurements a standard error is predicted for.
StderrTarget parse_target(const std::string& text) {
  const std::size_t eq = text.find('=');
  StderrTarget t;
  if (eq != std::string::npos) {
    t.measurement = text.substr(0, eq);
    try {
      std::size_t used = 0;
      t.max_stderr = std::stod(text.substr(eq + 1), &used);
      if (used == text.size() - eq - 1 && t.max_stderr > 0 &&
          procedures::stderr_measurement(t.measurement))
        return t;
    } catch (const std::exception&) {
    }
  }
  throw InputError("--target " + text +
                   ": give NAME=STDERR with NAME dt_ge_s, dt_ga_s or hysteresis_deg and STDERR > 0 "
                   "in the measurement's unit (s, s, deg)");
}

// Where the noise comes from, for the output.
struct Noise {
  estimation::UnitNoise values;
  std::string source;
  std::vector<std::string> notes;
};

Noise unit_noise(const PlanArgs& args, const station::Station& station) {
  Noise noise;
  noise.values = {station.unit_grade.gyro_arw_dpsh, station.unit_grade.accel_vrw_ug_rhz};
  noise.source = "the unit grade of station " + station.id;
  if (args.noise_from.empty()) return noise;
  const estimation::AnalysisResult a = estimation::analyze_capture(args.noise_from);
  noise.values = estimation::noise_from_analysis(a, noise.values, noise.notes);
  noise.source = "measured in " + args.noise_from;
  return noise;
}

std::string hms(double seconds) {
  const long s = std::lround(seconds);
  return fmt::format("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60);
}

std::string value_or_dash(const std::optional<double>& v, const char* unit) {
  return v ? fmt::format("{:.3g} {}", *v, unit) : "-";
}

nlohmann::json optional_json(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

nlohmann::json targets_json(const std::vector<StderrTarget>& targets) {
  nlohmann::json j = nlohmann::json::object();
  for (const StderrTarget& t : targets) j[t.measurement] = t.max_stderr;
  return j;
}

nlohmann::json measurements_json(const estimation::PrecisionPrediction& p) {
  return {{"dt_ge_s", {{"stderr_s", optional_json(p.dt_ge_stderr_s)}}},
          {"dt_ga_s", {{"stderr_s", optional_json(p.dt_ga_stderr_s)}}},
          {"hysteresis_deg", {{"stderr_deg", optional_json(p.hysteresis_stderr_deg)}}},
          {"linear",
           {{"min_detectable_delay_change_s", optional_json(p.min_nonlinearity_s)},
            {"power", estimation::kDetectionPower}}},
          {"inner_events", p.inner_events},
          {"flips", p.flips}};
}

nlohmann::json plan_json(const procedures::Procedure& proc, const Noise& noise,
                         const ProcedurePlan& plan) {
  nlohmann::json j;
  j["procedure"] = {{"name", proc.name}, {"version", proc.version}, {"source", proc.source}};
  j["noise"] = {{"gyro_arw_dpsh", noise.values.gyro_arw_dpsh},
                {"accel_vrw_ug_rhz", noise.values.accel_vrw_ug_rhz},
                {"source", noise.source},
                {"notes", noise.notes}};
  j["rig_time_s"] = plan.rig_time_s;
  j["estimate_step"] = nullptr;
  j["measurements"] = nullptr;
  if (plan.first_estimate) {
    const StepPlan& e = plan.steps[*plan.first_estimate];
    j["estimate_step"] = e.index + 1;
    if (e.prediction) j["measurements"] = measurements_json(*e.prediction);
  }
  j["steps"] = nlohmann::json::array();
  for (const StepPlan& s : plan.steps) {
    nlohmann::json step = {
        {"step", s.index + 1}, {"name", s.name}, {"type", s.type}, {"rig_time_s", s.rig_time_s}};
    if (s.prediction) {
      step["measurements"] = measurements_json(*s.prediction);
      step["blocks"] = s.prediction->blocks;
    }
    if (!s.targets.empty()) {
      step["targets"] = targets_json(s.targets);
      step["targeted"] = s.targeted;
      step["blocks_needed"] = s.blocks_needed ? nlohmann::json(*s.blocks_needed) : nullptr;
      if (s.targeted) {
        step["max_cycles"] = s.max_cycles;
        step["targets_met"] = s.targets_met;
      }
    }
    j["steps"].push_back(step);
  }
  return j;
}

std::string describe_targets(const StepPlan& s) {
  std::string text;
  for (const StderrTarget& t : s.targets) {
    const procedures::MeasurementInfo* info = procedures::stderr_measurement(t.measurement);
    text += fmt::format("{}{} stderr <= {:.3g} {}", text.empty() ? "" : ", ", t.measurement,
                        t.max_stderr, info ? info->unit : "");
  }
  return text;
}

void print_plan(const procedures::Procedure& proc, const station::Station& station,
                const Noise& noise, const ProcedurePlan& plan, std::ostream& out) {
  out << fmt::format("plan: {} {} ({}) on station {}\n", proc.name, proc.version, proc.source,
                     station.id);
  out << fmt::format(
      "noise: gyro ARW {:.3g} deg/sqrt(h), accelerometer VRW {:.3g} ug/sqrt(Hz) ({})\n",
      noise.values.gyro_arw_dpsh, noise.values.accel_vrw_ug_rhz, noise.source);
  for (const std::string& note : noise.notes) out << "  note: " << note << '\n';
  out << '\n';
  std::size_t name_w = 4;
  for (const StepPlan& s : plan.steps) name_w = std::max(name_w, s.name.size());
  const std::string row =
      "{:<3} {:<" + std::to_string(name_w) + "}  {:>8}  {:>7}  {:>12}  {:>12}  {:>14}  {:>12}\n";
  out << fmt::format(fmt::runtime(row), "", "step", "rig time", "blocks", "dt_ge stderr",
                     "dt_ga stderr", "h stderr", "non-linearity");
  for (const StepPlan& s : plan.steps) {
    std::string blocks;
    if (s.prediction && s.targeted)
      blocks = fmt::format("{}/{}", s.prediction->blocks, s.max_cycles);
    const estimation::PrecisionPrediction none;
    const estimation::PrecisionPrediction& p = s.prediction ? *s.prediction : none;
    out << fmt::format(fmt::runtime(row), s.index + 1, s.name,
                       s.type == "estimate" ? "-" : hms(s.rig_time_s), blocks,
                       s.prediction ? value_or_dash(p.dt_ge_stderr_s, "s") : "",
                       s.prediction ? value_or_dash(p.dt_ga_stderr_s, "s") : "",
                       s.prediction ? value_or_dash(p.hysteresis_stderr_deg, "deg") : "",
                       s.prediction ? value_or_dash(p.min_nonlinearity_s, "s") : "");
  }
  out << fmt::format("\nrig time of the procedure: {} ({:.0f} s)\n", hms(plan.rig_time_s),
                     plan.rig_time_s);
  out << fmt::format(
      "non-linearity: the smallest change of the apparent delay from the lowest to the highest "
      "rate that fails `linear` with {:.0f} % probability\n",
      100 * estimation::kDetectionPower);
  for (const StepPlan& s : plan.steps) {
    if (s.targets.empty()) continue;
    std::string outcome;
    if (s.targeted && s.targets_met)
      outcome = fmt::format("met after {} of at most {} blocks", *s.blocks_needed, s.max_cycles);
    else if (s.targeted)
      outcome = fmt::format("NOT met within max_cycles {}", s.max_cycles);
    if (s.blocks_needed)
      outcome += fmt::format("{}fewest cycles per rate that meet them (as blocks): {}",
                             outcome.empty() ? "" : "; ", *s.blocks_needed);
    else
      outcome += fmt::format("{}not met within {} cycles per rate", outcome.empty() ? "" : "; ",
                             std::max(100, s.max_cycles));
    out << fmt::format("targets of step {} ({}): {}\n", s.index + 1, describe_targets(s), outcome);
  }
}

Action setup(CLI::App& sub) {
  auto args = std::make_shared<PlanArgs>();
  sub.add_option("procedure", args->procedure,
                 "procedure file, or a built-in: acceptance (default), acceptance-1.0, "
                 "characterisation, ci-acceptance");
  sub.add_option("--station", args->station,
                 "station file: its unit grade (the random walks), site and limits; default: the "
                 "built-in simulated rig (the ICD grade)");
  sub.add_option("--noise-from", args->noise_from,
                 "capture file: take the random walks measured in it instead of the station's");
  sub.add_option("--target", args->targets,
                 "NAME=STDERR (dt_ge_s, dt_ga_s, hysteresis_deg): plan the fewest cycles per rate "
                 "that reach it for the steps without targets of their own (repeatable)");
  sub.add_flag("--json", args->json, "print the plan as JSON on stdout");
  return [args]() {
    const station::Station station = args->station.empty() ? station::default_sim_station()
                                                           : station::load_station(args->station);
    const procedures::Procedure proc =
        procedures::resolve_procedure(args->procedure, station.limits);
    procedures::PlanOptions options;
    for (const std::string& t : args->targets) options.targets.push_back(parse_target(t));
    const Noise noise = unit_noise(*args, station);
    options.noise = noise.values;
    options.lat_deg = station.site.lat_deg;
    options.height_m = station.site.height_m;
    const ProcedurePlan plan = procedures::plan_procedure(proc, options);
    if (args->json)
      std::cout << plan_json(proc, noise, plan).dump(1) << '\n';
    else
      print_plan(proc, station, noise, plan, std::cout);
    return terminal::kExitOk;
  };
}

const RegisterCommand kRegister{
    {"plan", "predict a procedure's rig time and the precision of its estimates", setup}};

}  // namespace
}  // namespace hilt::cli
