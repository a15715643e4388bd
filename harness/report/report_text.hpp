#pragma once
// Number formatting shared by the report's text: fixed decimals, never "-0.00".
#include <cmath>
#include <cstdio>
#include <string>

namespace hilt::report {

inline std::string fixed(double value, int decimals) {
  if (std::abs(value) < 0.5 * std::pow(10.0, -decimals)) value = 0;  // no "-0.00"
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

}  // namespace hilt::report
