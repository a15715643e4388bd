#pragma once
// Control-chart rules and process capability over a series of individual values (SPC), pure
// functions of the numbers: the Western Electric rules 1-4 and the Nelson rules 1-8 with their
// run lengths as the rules define them, Cp/Cpk from the within (moving-range) sigma and Pp/Ppk
// from the overall sigma. `hilt trend` applies them (db/trend.hpp, docs/fleet.md "Control-chart
// rules").
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace hilt::db {

enum class RuleSet { kNone, kWesternElectric, kNelson };

// "none", "we", "nelson"; the inverse throws hilt::InputError listing them.
std::string_view to_string(RuleSet rules) noexcept;
RuleSet parse_rule_set(std::string_view text);

// One rule of a set: its id ("WE1".."WE4", "N1".."N8"), what it looks for, and its window.
struct ControlRule {
  std::string_view id;
  std::string_view description;
  std::size_t window = 1;  // consecutive points the rule looks at
};
std::span<const ControlRule> rules_of(RuleSet rules) noexcept;

// One violation: the rule, the points involved (indices into the series, ascending) and the first
// point at which the rule was met (the last point of its first window). Windows of one rule that
// overlap or touch make one violation (ten points beyond 3 sigma in a row are one shift, not ten).
struct Violation {
  std::string rule;
  std::string description;
  std::vector<std::size_t> points;
  std::size_t signal = 0;
};

// The rules of `rules` over values[first, last) with the chart's center line and sigma; windows
// never reach outside [first, last) (a baseline and the points after it are judged apart). No
// violation when sigma is not positive (the zones are undefined). Ordered by rule, then signal.
std::vector<Violation> find_violations(std::span<const double> values, std::size_t first,
                                       std::size_t last, double center, double sigma,
                                       RuleSet rules);

// The moving-range constant d2 for ranges of two consecutive points.
inline constexpr double kMovingRangeD2 = 1.128;
// MR-bar / d2 (0 for fewer than two values).
double moving_range_sigma(std::span<const double> values) noexcept;
// The sample standard deviation (n - 1; 0 for fewer than two values).
double sample_stddev(std::span<const double> values) noexcept;
double mean_of(std::span<const double> values) noexcept;

// Process capability against the limits (either may be absent): Cp = (USL - LSL) / 6 sigma,
// Cpk = min(USL - mean, mean - LSL) / 3 sigma (the one side there is when only one limit), with
// sigma the within sigma (MR-bar / 1.128) for Cp/Cpk and the overall sample standard deviation
// for Pp/Ppk. Indices are absent when they cannot be computed (a missing limit for Cp/Pp, fewer
// than two values, a sigma of 0).
struct Capability {
  std::size_t n = 0;
  double mean = 0;
  double sigma_within = 0;
  double sigma_overall = 0;
  std::optional<double> lsl{}, usl{};
  std::optional<double> cp{}, cpk{}, pp{}, ppk{};
};
Capability capability(std::span<const double> values, std::optional<double> lsl,
                      std::optional<double> usl);

}  // namespace hilt::db
