#include "core/verdict.hpp"

#include <array>
#include <cmath>
#include <string>
#include <utility>

#include "core/error.hpp"

namespace hilt {
namespace {

template <typename Enum, std::size_t N>
using Names = std::array<std::pair<Enum, std::string_view>, N>;

constexpr Names<Verdict, 4> kVerdictNames = {{
    {Verdict::kPass, "pass"},
    {Verdict::kFail, "fail"},
    {Verdict::kNone, "none"},
    {Verdict::kMarginal, "marginal"},
}};

constexpr Names<StepStatus, 8> kStepStatusNames = {{
    {StepStatus::kRunning, "running"},
    {StepStatus::kPassed, "passed"},
    {StepStatus::kFailed, "failed"},
    {StepStatus::kDone, "done"},
    {StepStatus::kSkipped, "skipped"},
    {StepStatus::kAborted, "aborted"},
    {StepStatus::kError, "error"},
    {StepStatus::kInterrupted, "interrupted"},
}};

constexpr Names<RunStatus, 6> kRunStatusNames = {{
    {RunStatus::kRunning, "running"},
    {RunStatus::kPassed, "passed"},
    {RunStatus::kFailed, "failed"},
    {RunStatus::kAborted, "aborted"},
    {RunStatus::kError, "error"},
    {RunStatus::kInterrupted, "interrupted"},
}};

template <typename Enum, std::size_t N>
std::string_view name_of(Enum value, const Names<Enum, N>& names) noexcept {
  for (const auto& [v, name] : names) {
    if (v == value) return name;
  }
  return "?";
}

template <typename Enum, std::size_t N>
Enum parse_name(std::string_view text, const Names<Enum, N>& names, std::string_view what) {
  std::string valid;
  for (const auto& [value, name] : names) {
    if (name == text) return value;
    valid += (valid.empty() ? "" : ", ") + std::string(name);
  }
  throw InputError("unknown " + std::string(what) + " '" + std::string(text) +
                   "' (valid: " + valid + ")");
}

}  // namespace

std::string_view to_string(Verdict verdict) noexcept { return name_of(verdict, kVerdictNames); }
std::string_view to_string(StepStatus status) noexcept { return name_of(status, kStepStatusNames); }
std::string_view to_string(RunStatus status) noexcept { return name_of(status, kRunStatusNames); }

Verdict parse_verdict(std::string_view text) { return parse_name(text, kVerdictNames, "verdict"); }
StepStatus parse_step_status(std::string_view text) {
  return parse_name(text, kStepStatusNames, "step status");
}
RunStatus parse_run_status(std::string_view text) {
  return parse_name(text, kRunStatusNames, "run status");
}

Verdict judge(double value, std::optional<double> low, std::optional<double> high,
              std::optional<bool> expected) noexcept {
  if (!low && !high && !expected) return Verdict::kNone;
  if (std::isnan(value)) return Verdict::kFail;
  if (expected && (value != 0.0) != *expected) return Verdict::kFail;
  if (low && value < *low) return Verdict::kFail;
  if (high && value > *high) return Verdict::kFail;
  return Verdict::kPass;
}

Verdict judge(double value, std::optional<double> low, std::optional<double> high,
              std::optional<bool> expected, std::optional<double> marginal_low,
              std::optional<double> marginal_high) noexcept {
  const Verdict verdict = judge(value, low, high, expected);
  if (verdict != Verdict::kPass) return verdict;
  if ((marginal_low && value < *marginal_low) || (marginal_high && value > *marginal_high))
    return Verdict::kMarginal;
  return Verdict::kPass;
}

}  // namespace hilt
