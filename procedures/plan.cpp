#include "procedures/plan.hpp"

#include "core/error.hpp"
#include "procedures/measurement_names.hpp"
#include "procedures/scheme_timing.hpp"

namespace hilt::procedures {
namespace {

// A plain scheme's capture closes at the next step, a poll after the scheme ends.
constexpr double kPlainTailS = 0.05;

// The geometry of a scheme step as the engine runs it (engine.cpp): a targeted one in blocks of
// one cycle with the rest after each block.
estimation::SchemeGeometry geometry_of(const SchemeParams& s, bool as_blocks,
                                       const PlanOptions& options) {
  estimation::SchemeGeometry g;
  g.inner_rates_dps = s.inner_rates_dps;
  g.cycles = as_blocks ? 1 : s.cycles;
  g.outer_rate_dps = s.outer_rate_dps;
  g.outer_angle_deg = s.outer_angle_deg;
  g.rest_s = s.rest_s;
  g.tail_s = as_blocks ? s.rest_s : kPlainTailS;
  g.inner_accel_dps2 = kInnerAccelDps2;
  g.outer_accel_dps2 = kOuterAccelDps2;
  g.lat_deg = options.lat_deg;
  g.height_m = options.height_m;
  return g;
}

bool meets(const estimation::PrecisionPrediction& p, const std::vector<StderrTarget>& targets) {
  for (const StderrTarget& t : targets) {
    const std::optional<double> stderr_value = predicted_stderr(p, t.measurement);
    if (!stderr_value || *stderr_value > t.max_stderr) return false;
  }
  return !targets.empty();
}

// Predictions after 1 .. max_search_blocks blocks of `s`; the fewest that meet the targets.
std::vector<estimation::PrecisionPrediction> plan_blocks(const SchemeParams& s,
                                                         const std::vector<StderrTarget>& targets,
                                                         const PlanOptions& options,
                                                         StepPlan& step) {
  const int most = std::max(options.max_search_blocks, s.max_cycles);
  std::vector<estimation::PrecisionPrediction> by_blocks =
      estimation::predict_blocks(geometry_of(s, true, options), most, options.noise);
  step.targets = targets;
  for (const estimation::PrecisionPrediction& p : by_blocks) {
    if (meets(p, targets)) {
      step.blocks_needed = p.blocks;
      break;
    }
  }
  return by_blocks;
}

void plan_targeted(const SchemeParams& s, const PlanOptions& options, StepPlan& step) {
  const std::vector<estimation::PrecisionPrediction> by_blocks =
      plan_blocks(s, s.target_stderr, options, step);
  step.targeted = true;
  step.max_cycles = s.max_cycles;
  step.targets_met = step.blocks_needed && *step.blocks_needed <= s.max_cycles;
  const int blocks = step.targets_met ? *step.blocks_needed : s.max_cycles;
  step.prediction = by_blocks[static_cast<std::size_t>(blocks - 1)];
  step.rig_time_s = targeted_scheme_duration_s(s, blocks);
}

// The schemes of the open capture phase, in order.
class Phase {
 public:
  void add(const estimation::SchemeGeometry& g) { pieces_.push_back(g); }
  // Rig time of other steps while the capture is open: rest at the end of the capture.
  void add_rest(double seconds) {
    if (!pieces_.empty()) pieces_.back().tail_s += seconds;
  }
  estimation::PrecisionPrediction predict(const PlanOptions& options) const {
    return estimation::predict_precision(pieces_, options.noise);
  }
  void clear() { pieces_.clear(); }

 private:
  std::vector<estimation::SchemeGeometry> pieces_;
};

}  // namespace

std::optional<double> predicted_stderr(const estimation::PrecisionPrediction& p,
                                       std::string_view measurement) {
  if (measurement == measurement::kDtGe.name) return p.dt_ge_stderr_s;
  if (measurement == measurement::kDtGa.name) return p.dt_ga_stderr_s;
  if (measurement == measurement::kHysteresis.name) return p.hysteresis_stderr_deg;
  throw InputError("hilt plan: no standard error is predicted for '" + std::string(measurement) +
                   "' (dt_ge_s, dt_ga_s, hysteresis_deg)");
}

ProcedurePlan plan_procedure(const Procedure& procedure, const PlanOptions& options) {
  if (const std::string bad = options.noise.validate(); !bad.empty())
    throw InputError("hilt plan: unit noise " + bad);
  for (const StderrTarget& t : options.targets) (void)predicted_stderr({}, t.measurement);
  ProcedurePlan plan;
  Phase phase;
  std::optional<estimation::PrecisionPrediction> last;
  for (std::size_t i = 0; i < procedure.steps.size(); ++i) {
    const Step& step = procedure.steps[i];
    StepPlan& sp = plan.steps.emplace_back();
    sp.index = static_cast<int>(i);
    sp.name = step.name;
    sp.type = step.type;
    sp.rig_time_s = step_duration_s(step);
    const SchemeParams* scheme = nullptr;
    if (const auto* s = std::get_if<SchemeStep>(&step.params)) scheme = &s->scheme;
    if (const auto* v = std::get_if<VerifyStep>(&step.params)) scheme = &v->scheme;
    if (scheme && scheme->targeted()) {
      plan_targeted(*scheme, options, sp);  // the only scheme of its phase (loader)
      last = sp.prediction;
      estimation::SchemeGeometry blocks = geometry_of(*scheme, true, options);
      blocks.blocks = sp.prediction->blocks;
      phase.add(blocks);
    } else if (scheme) {
      phase.add(geometry_of(*scheme, false, options));
      last = sp.prediction = phase.predict(options);
      if (!options.targets.empty()) plan_blocks(*scheme, options.targets, options, sp);
    } else if (step.type == "estimate") {
      sp.prediction = last;
      if (!plan.first_estimate) plan.first_estimate = i;
    } else {
      phase.add_rest(sp.rig_time_s);
    }
    if (step.type == "estimate" || step.type == "verify") {
      phase.clear();
      last.reset();
    }
    plan.rig_time_s += sp.rig_time_s;
  }
  return plan;
}

}  // namespace hilt::procedures
