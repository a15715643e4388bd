#include "db/records.hpp"

#include <array>
#include <cmath>
#include <string>
#include <utility>

#include "core/error.hpp"

namespace hilt::db {
namespace {

template <typename Enum, std::size_t N>
Enum parse_name(std::string_view text,
                const std::array<std::pair<Enum, std::string_view>, N>& names,
                std::string_view what) {
  std::string valid;
  for (const auto& [value, name] : names) {
    if (name == text) return value;
    valid += (valid.empty() ? "" : ", ") + std::string(name);
  }
  throw hilt::InputError("unknown " + std::string(what) + " '" + std::string(text) +
                         "' (valid: " + valid + ")");
}

constexpr std::array<std::pair<RunStatus, std::string_view>, 6> kRunStatusNames = {{
    {RunStatus::running, "running"},
    {RunStatus::passed, "passed"},
    {RunStatus::failed, "failed"},
    {RunStatus::aborted, "aborted"},
    {RunStatus::error, "error"},
    {RunStatus::interrupted, "interrupted"},
}};

constexpr std::array<std::pair<StepStatus, std::string_view>, 8> kStepStatusNames = {{
    {StepStatus::running, "running"},
    {StepStatus::passed, "passed"},
    {StepStatus::failed, "failed"},
    {StepStatus::done, "done"},
    {StepStatus::skipped, "skipped"},
    {StepStatus::aborted, "aborted"},
    {StepStatus::error, "error"},
    {StepStatus::interrupted, "interrupted"},
}};

constexpr std::array<std::pair<Verdict, std::string_view>, 3> kVerdictNames = {{
    {Verdict::pass, "pass"},
    {Verdict::fail, "fail"},
    {Verdict::none, "none"},
}};

template <typename Enum, std::size_t N>
std::string_view name_of(Enum value,
                         const std::array<std::pair<Enum, std::string_view>, N>& names) noexcept {
  for (const auto& [v, name] : names) {
    if (v == value) return name;
  }
  return "?";
}

}  // namespace

std::string_view to_string(RunStatus status) noexcept { return name_of(status, kRunStatusNames); }
std::string_view to_string(StepStatus status) noexcept { return name_of(status, kStepStatusNames); }
std::string_view to_string(Verdict verdict) noexcept { return name_of(verdict, kVerdictNames); }

RunStatus parse_run_status(std::string_view text) {
  return parse_name(text, kRunStatusNames, "run status");
}
StepStatus parse_step_status(std::string_view text) {
  return parse_name(text, kStepStatusNames, "step status");
}
Verdict parse_verdict(std::string_view text) { return parse_name(text, kVerdictNames, "verdict"); }

Verdict judge(double value, std::optional<double> low, std::optional<double> high,
              std::optional<bool> expected) noexcept {
  if (!low && !high && !expected) return Verdict::none;
  if (std::isnan(value)) return Verdict::fail;
  if (expected && (value != 0.0) != *expected) return Verdict::fail;
  if (low && value < *low) return Verdict::fail;
  if (high && value > *high) return Verdict::fail;
  return Verdict::pass;
}

}  // namespace hilt::db
