#pragma once
// The precision plan of a procedure (`hilt plan`): per step the rig time and, for the scheme,
// estimate and verify steps, the standard errors of dt_ge, dt_ga and h and the power of the
// linearity check that their capture phase will give (estimation/precision_plan.hpp: the
// estimators on the phase's geometry with the unit's noise); for a precision-targeted scheme the
// blocks it will run; and the inverse: the fewest cycles per rate (blocks of a targeted scheme)
// that reach the targets.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "estimation/precision_plan.hpp"
#include "procedures/procedure.hpp"

namespace hilt::procedures {

struct PlanOptions {
  estimation::UnitNoise noise;
  double lat_deg = 40.0, height_m = 50.0;  // the station's site (normal gravity)
  // Targets for the steps that have none of their own (`hilt plan --target`).
  std::vector<StderrTarget> targets;
  int max_search_blocks = 100;  // the inverse looks this far (the ICD's most cycles)
};

struct StepPlan {
  int index = 0;  // in the procedure, 0-based
  std::string name, type;
  double rig_time_s = 0;
  // Scheme, estimate and verify steps: what the estimate of the capture phase will be after the
  // step (a targeted scheme: after the blocks it will run).
  std::optional<estimation::PrecisionPrediction> prediction;
  // The step's own targets (a targeted scheme) or PlanOptions::targets, and the fewest blocks of
  // one cycle at every rate that reach them (none: not within max_search_blocks).
  std::vector<StderrTarget> targets;
  bool targeted = false;  // the step's own targets: it stops at the blocks predicted
  int max_cycles = 0;
  std::optional<int> blocks_needed;
  bool targets_met = false;  // targeted: within max_cycles
};

struct ProcedurePlan {
  std::vector<StepPlan> steps;
  double rig_time_s = 0;
  std::optional<std::size_t> first_estimate;  // index into steps of the first estimate step
};

// Throws hilt::InputError for an invalid noise or a target the plan cannot predict.
ProcedurePlan plan_procedure(const Procedure& procedure, const PlanOptions& options);

// The predicted standard error of a target's measurement (dt_ge_s, dt_ga_s, hysteresis_deg).
std::optional<double> predicted_stderr(const estimation::PrecisionPrediction& prediction,
                                       std::string_view measurement);

}  // namespace hilt::procedures
