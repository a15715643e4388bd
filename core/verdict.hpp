#pragma once
// The vocabulary of a run's record: a measurement's verdict against its limits, a step's and a
// run's status, each with its one text (what the database stores, JSON and reports show). In core
// because both the step engine (procedures/, which never links the database) and the results
// database (db/, standalone) speak it, and so do the faces that show them.
#include <optional>
#include <string_view>

namespace hilt {

// A measurement against its limits; kNone when it has no limit (data only).
enum class Verdict { kPass, kFail, kNone };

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

// "pass", "fail", "none"; "running", "passed", ..., "interrupted".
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

}  // namespace hilt
