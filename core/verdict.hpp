#pragma once
// The vocabulary of a run's record: a measurement's verdict against its limits, a step's and a
// run's status, each with its one text (what the database stores, JSON and reports show). In core
// because both the step engine (procedures/, which never links the database) and the results
// database (db/, standalone) speak it, and so do the faces that show them.
#include <optional>
#include <string_view>

namespace hilt {

// A measurement against its limits; kNone when it has no limit (data only). kMarginal: inside the
// pass band but outside the limit's marginal band (docs/procedures.md, "Marginal results"): it
// passes, and it is flagged.
enum class Verdict { kPass, kFail, kNone, kMarginal };

// kRunning is written before a step starts; the engine ends it kPassed or kFailed (limits judged),
// kDone (completed, no verdict of its own), kSkipped, kAborted or kError. kInterrupted is set at a
// later open of the database when the process that wrote the step is gone.
enum class StepStatus {
  kRunning,
  kPassed,
  kFailed,
  kDone,
  kSkipped,
  kAborted,
  kError,
  kInterrupted
};

// kRunning is written before the first motion; the engine ends a run kPassed, kFailed, kAborted or
// kError; kInterrupted as for a step (docs/database.md, "interrupted runs").
enum class RunStatus { kRunning, kPassed, kFailed, kAborted, kError, kInterrupted };

// "pass", "fail", "none", "marginal"; "running", "passed", ..., "interrupted".
std::string_view to_string(Verdict verdict) noexcept;
std::string_view to_string(StepStatus status) noexcept;
std::string_view to_string(RunStatus status) noexcept;
// The inverse; throw hilt::InputError naming the text and listing the valid names.
Verdict parse_verdict(std::string_view text);
StepStatus parse_step_status(std::string_view text);
RunStatus parse_run_status(std::string_view text);

// The verdict of a value against its limits, inclusive: kNone without limits; kFail for NaN with
// any limit; a boolean limit (`expected`) passes when (value != 0) == expected; numeric limits when
// low <= value <= high (either may be absent).
Verdict judge(double value, std::optional<double> low, std::optional<double> high,
              std::optional<bool> expected) noexcept;
// The same with a marginal band inside the pass band: a passing value below marginal_low or above
// marginal_high (either may be absent) is kMarginal.
Verdict judge(double value, std::optional<double> low, std::optional<double> high,
              std::optional<bool> expected, std::optional<double> marginal_low,
              std::optional<double> marginal_high) noexcept;

// kPass or kMarginal: the value is within its limits.
constexpr bool passes(Verdict verdict) noexcept {
  return verdict == Verdict::kPass || verdict == Verdict::kMarginal;
}

}  // namespace hilt
