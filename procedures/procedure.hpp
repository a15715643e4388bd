#pragma once
// A procedure as plain data (hardware and test differences are files, validated before anything
// moves): what a YAML procedure file declares, validated, with the source position of every step
// and limit so later errors can still name file:line:column. Nothing in a procedure is code; the
// step engine (engine.hpp) gives each step type its meaning.
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "core/diagnostics.hpp"

namespace hilt::procedures {

using hilt::SourcePos;

// One limit on a measurement. Numeric: low <= value <= high (either may be absent; max_abs in the
// file gives low = -max_abs, high = +max_abs). Boolean: value must equal `expected`.
// any_of: passes when at least one alternative passes (e.g. hysteresis not significant, or small);
// it is recorded as a boolean measurement named `name`.
struct Limit {
  std::string name;  // measurement name, or the recorded name of an any_of limit
  std::optional<double> low;
  std::optional<double> high;
  std::optional<bool> expected;
  std::vector<Limit> any_of;
  SourcePos pos;
};

// A standard error a precision-targeted scheme runs until: the estimate of `measurement` (dt_ge_s,
// dt_ga_s or hysteresis_deg) with a standard error of at most `max_stderr` (its unit).
struct StderrTarget {
  std::string measurement;
  double max_stderr = 0;
  SourcePos pos;
};

// Rotation scheme of the unit's gimbals (ICD SET_SCHEME), run once per inner rate, in turn.
// Precision-targeted (target_stderr given): blocks of one cycle at every rate, each followed by a
// rest and an estimate of the data so far, until every target is met or max_cycles blocks have run.
struct SchemeParams {
  std::vector<double> inner_rates_dps{6.0};
  int cycles = 4;
  double outer_rate_dps = 30.0;
  double outer_angle_deg = 180.0;
  double rest_s = 10.0;  // at rest before each scheme (a clean start for the estimators)
  std::vector<StderrTarget> target_stderr;
  int max_cycles = 0;  // most blocks a targeted scheme runs
  bool targeted() const noexcept { return !target_stderr.empty(); }
};

// Turntable to a body attitude (ENU: heading = pitch = roll = 0), settle, then verify against the
// attitude the unit itself reports.
struct AttitudeStep {
  double heading_deg = 0, pitch_deg = 0, roll_deg = 0;
  double max_rate_dps = 20.0;
  double accel_dps2 = 20.0;
  double settle_s = 5.0;
  double tolerance_deg = 0.05;  // |unit attitude - requested| per angle
  double timeout_s = 120.0;     // in position within this rig time
};

// NAV_RESET with the station's site position (or the position given), then wait `settle_s`.
struct NavResetStep {
  std::optional<double> lat_deg, lon_deg, height_m;
  double settle_s = 5.0;
};

struct SchemeStep {
  SchemeParams scheme;
};

// Analyses the capture of the current phase; its measurements are judged against `limits`.
struct EstimateStep {
  std::vector<Limit> limits;
};

// SET_COMPENSATION with the last estimates; later captures belong to the verification phase.
struct CompensateStep {};

// A (shorter) scheme after compensation, analysed; residual asynchronies judged by `limits`.
struct VerifyStep {
  SchemeParams scheme;
  std::vector<Limit> limits;
};

struct WaitStep {
  double duration_s = 0;
};

// A question to the operator; skipped when the run is not interactive (CI).
struct PromptStep {
  std::string message;
};

using StepParams = std::variant<AttitudeStep, NavResetStep, SchemeStep, EstimateStep,
                                CompensateStep, VerifyStep, WaitStep, PromptStep>;

struct Step {
  std::string type;  // the YAML key: attitude, nav_reset, scheme, ...
  std::string name;  // shown and recorded; defaults to a description of the step
  StepParams params;
  SourcePos pos;
};

struct Procedure {
  std::string name;
  std::string version;
  std::string description;
  std::string source;  // file path, or "built-in:<name>"
  std::string text;    // the file's exact text (stored with the run)
  std::string sha256;  // of text
  std::vector<Step> steps;
};

}  // namespace hilt::procedures
