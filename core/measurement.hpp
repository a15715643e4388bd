#pragma once
// One measured value with its limits and verdict: the one shape a measurement has from the step
// engine that judges it (procedures/) through the results database (db/), the fleet's upload, the
// JSON of `hilt show` and the panel, to the run's report. In core because all of them speak it.
#include <optional>
#include <string>

#include "core/verdict.hpp"

namespace hilt {

// Numeric limits: low <= value <= high (either may be absent). Boolean limits (e.g. linear =
// true): value is 1 or 0 and `expected` holds the required value.
struct Measurement {
  std::string name{};
  double value = 0;
  std::string unit{};  // physical unit of value and limits ("s", "deg", "%", "" for booleans)
  std::optional<double> low{};
  std::optional<double> high{};
  std::optional<bool> expected{};
  std::optional<double> std_error{};  // standard error of an estimate, same unit as value
  // The marginal band inside [low, high] (schema version 5): a passing value outside it is
  // Verdict::kMarginal.
  std::optional<double> marginal_low{};
  std::optional<double> marginal_high{};
  Verdict verdict = Verdict::kNone;
};

// The verdict its limits give the measurement's value.
inline Verdict judge(const Measurement& m) noexcept {
  return judge(m.value, m.low, m.high, m.expected, m.marginal_low, m.marginal_high);
}

}  // namespace hilt
