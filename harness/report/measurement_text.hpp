#pragma once
// How a measurement's numbers and limits read, the same wherever they are shown: `hilt run`'s
// verdict table, `hilt show`, the exports and the HTML report.
#include <optional>
#include <string>

namespace hilt::report {

// Significant digits for format_number; kShortest: the shortest text that reads back as the same
// double (exports, limits: exactly what was stored).
inline constexpr int kShortest = 0;

// "0.00035", "1e-05", "-2.5"; "NaN", "inf", "-inf" for those. significant > 0: that many
// significant digits, as printf's %g (trailing zeros dropped).
std::string format_number(double value, int significant = kShortest);

// The limits of a measurement, numbers as format_number(kShortest):
//   expected            "= true", "= false"
//   low == -high        "|x| <= 0.05"
//   low and high        "[0.001, 0.002]"
//   high only           "<= 0.1"
//   low only            ">= 0.999"
//   none                ""
std::string format_limit(std::optional<double> low, std::optional<double> high,
                         std::optional<bool> expected);
// The same followed by a marginal band when there is one: "|x| <= 1e-05, marginal |x| <= 7e-06".
std::string format_limit(std::optional<double> low, std::optional<double> high,
                         std::optional<bool> expected, std::optional<double> marginal_low,
                         std::optional<double> marginal_high);

}  // namespace hilt::report
