#include "harness/report/measurement_text.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace hilt::report {

std::string format_number(double value, int significant) {
  if (std::isnan(value)) return "NaN";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[64];
  if (significant > 0) {
    const int n = std::snprintf(buffer, sizeof buffer, "%.*g", significant, value);
    return std::string(buffer, static_cast<std::size_t>(n));
  }
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string format_limit(std::optional<double> low, std::optional<double> high,
                         std::optional<bool> expected) {
  if (expected) return *expected ? "= true" : "= false";
  if (low && high && *low == -*high) return "|x| <= " + format_number(*high);
  if (low && high) return "[" + format_number(*low) + ", " + format_number(*high) + "]";
  if (high) return "<= " + format_number(*high);
  if (low) return ">= " + format_number(*low);
  return "";
}

std::string format_limit(std::optional<double> low, std::optional<double> high,
                         std::optional<bool> expected, std::optional<double> marginal_low,
                         std::optional<double> marginal_high) {
  std::string text = format_limit(low, high, expected);
  if (marginal_low || marginal_high)
    text += ", marginal " + format_limit(marginal_low, marginal_high, std::nullopt);
  return text;
}

}  // namespace hilt::report
