#include "db/control_rules.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/error.hpp"

namespace hilt::db {
namespace {

constexpr std::array<ControlRule, 4> kWesternElectric = {{
    {"WE1", "one point beyond 3 sigma", 1},
    {"WE2", "two of three consecutive points beyond 2 sigma on the same side", 3},
    {"WE3", "four of five consecutive points beyond 1 sigma on the same side", 5},
    {"WE4", "eight consecutive points on the same side of the center line", 8},
}};

constexpr std::array<ControlRule, 8> kNelson = {{
    {"N1", "one point beyond 3 sigma", 1},
    {"N2", "nine points in a row on the same side of the center line", 9},
    {"N3", "six points in a row steadily increasing or decreasing", 6},
    {"N4", "fourteen points in a row alternating up and down", 14},
    {"N5", "two of three points in a row beyond 2 sigma on the same side", 3},
    {"N6", "four of five points in a row beyond 1 sigma on the same side", 5},
    {"N7", "fifteen points in a row within 1 sigma of the center line", 15},
    {"N8", "eight points in a row beyond 1 sigma, on both sides", 8},
}};

// The points of the window [begin, begin + size) whose z (in sigmas from the center) satisfies
// `beyond` on one side, when at least `count` of them do; else empty.
template <typename Beyond>
std::vector<std::size_t> count_on_one_side(std::span<const double> z, std::size_t begin,
                                           std::size_t size, std::size_t count, Beyond beyond) {
  for (const double side : {1.0, -1.0}) {
    std::vector<std::size_t> hits;
    for (std::size_t i = begin; i < begin + size; ++i)
      if (beyond(side * z[i])) hits.push_back(i);
    if (hits.size() >= count) return hits;
  }
  return {};
}

std::vector<std::size_t> all_of(std::size_t begin, std::size_t size) {
  std::vector<std::size_t> points(size);
  for (std::size_t i = 0; i < size; ++i) points[i] = begin + i;
  return points;
}

// The points a rule finds in the window [begin, begin + size): empty when it is not met.
std::vector<std::size_t> check(std::string_view id, std::span<const double> x,
                               std::span<const double> z, std::size_t begin, std::size_t size) {
  const std::size_t end = begin + size;
  if (id == "WE1" || id == "N1")
    return std::abs(z[begin]) > 3 ? all_of(begin, 1) : std::vector<std::size_t>{};
  if (id == "WE2" || id == "N5")
    return count_on_one_side(z, begin, size, 2, [](double v) { return v > 2; });
  if (id == "WE3" || id == "N6")
    return count_on_one_side(z, begin, size, 4, [](double v) { return v > 1; });
  if (id == "WE4" || id == "N2")
    return count_on_one_side(z, begin, size, size, [](double v) { return v > 0; });
  if (id == "N3") {
    bool up = true, down = true;
    for (std::size_t i = begin + 1; i < end; ++i) {
      up = up && x[i] > x[i - 1];
      down = down && x[i] < x[i - 1];
    }
    return up || down ? all_of(begin, size) : std::vector<std::size_t>{};
  }
  if (id == "N4") {
    for (std::size_t i = begin + 2; i < end; ++i) {
      const double before = x[i - 1] - x[i - 2], after = x[i] - x[i - 1];
      if (!(before * after < 0)) return {};
    }
    return all_of(begin, size);
  }
  if (id == "N7") {
    for (std::size_t i = begin; i < end; ++i)
      if (!(std::abs(z[i]) < 1)) return {};
    return all_of(begin, size);
  }
  if (id == "N8") {
    bool above = false, below = false;
    for (std::size_t i = begin; i < end; ++i) {
      if (!(std::abs(z[i]) > 1)) return {};
      (z[i] > 0 ? above : below) = true;
    }
    return above && below ? all_of(begin, size) : std::vector<std::size_t>{};
  }
  return {};
}

}  // namespace

std::string_view to_string(RuleSet rules) noexcept {
  switch (rules) {
    case RuleSet::kWesternElectric:
      return "we";
    case RuleSet::kNelson:
      return "nelson";
    case RuleSet::kNone:
      break;
  }
  return "none";
}

RuleSet parse_rule_set(std::string_view text) {
  for (const RuleSet r : {RuleSet::kWesternElectric, RuleSet::kNelson, RuleSet::kNone})
    if (to_string(r) == text) return r;
  throw InputError("--rules " + std::string(text) +
                   ": unknown rule set (valid: we (Western Electric 1-4), nelson (Nelson 1-8), "
                   "none)");
}

std::span<const ControlRule> rules_of(RuleSet rules) noexcept {
  switch (rules) {
    case RuleSet::kWesternElectric:
      return kWesternElectric;
    case RuleSet::kNelson:
      return kNelson;
    case RuleSet::kNone:
      break;
  }
  return {};
}

std::vector<Violation> find_violations(std::span<const double> values, std::size_t first,
                                       std::size_t last, double center, double sigma,
                                       RuleSet rules) {
  std::vector<Violation> found;
  last = std::min(last, values.size());
  if (!(sigma > 0) || first >= last) return found;
  std::vector<double> z(values.size());
  for (std::size_t i = first; i < last; ++i) z[i] = (values[i] - center) / sigma;
  for (const ControlRule& rule : rules_of(rules)) {
    if (last - first < rule.window) continue;
    std::optional<std::size_t> open;  // the violation the next window may extend
    std::size_t last_window_end = 0;
    for (std::size_t begin = first; begin + rule.window <= last; ++begin) {
      const std::vector<std::size_t> points = check(rule.id, values, z, begin, rule.window);
      if (points.empty()) continue;
      const std::size_t window_end = begin + rule.window - 1;
      if (!open || begin > last_window_end + 1) {
        found.push_back({std::string(rule.id), std::string(rule.description), {}, window_end});
        open = found.size() - 1;
      }
      std::vector<std::size_t>& into = found[*open].points;
      for (const std::size_t p : points)
        if (std::find(into.begin(), into.end(), p) == into.end()) into.push_back(p);
      std::sort(into.begin(), into.end());
      last_window_end = window_end;
    }
  }
  return found;
}

double mean_of(std::span<const double> values) noexcept {
  if (values.empty()) return 0;
  double sum = 0;
  for (const double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

double moving_range_sigma(std::span<const double> values) noexcept {
  if (values.size() < 2) return 0;
  double sum = 0;
  for (std::size_t i = 1; i < values.size(); ++i) sum += std::abs(values[i] - values[i - 1]);
  return sum / static_cast<double>(values.size() - 1) / kMovingRangeD2;
}

double sample_stddev(std::span<const double> values) noexcept {
  if (values.size() < 2) return 0;
  const double mean = mean_of(values);
  double squares = 0;
  for (const double v : values) squares += (v - mean) * (v - mean);
  return std::sqrt(squares / static_cast<double>(values.size() - 1));
}

Capability capability(std::span<const double> values, std::optional<double> lsl,
                      std::optional<double> usl) {
  Capability c;
  c.n = values.size();
  c.lsl = lsl;
  c.usl = usl;
  c.mean = mean_of(values);
  c.sigma_within = moving_range_sigma(values);
  c.sigma_overall = sample_stddev(values);
  auto indices = [&](double sigma, std::optional<double>& spread, std::optional<double>& centred) {
    if (c.n < 2 || !(sigma > 0)) return;
    if (lsl && usl) spread = (*usl - *lsl) / (6 * sigma);
    std::optional<double> upper, lower;
    if (usl) upper = (*usl - c.mean) / (3 * sigma);
    if (lsl) lower = (c.mean - *lsl) / (3 * sigma);
    if (upper && lower)
      centred = std::min(*upper, *lower);
    else if (upper)
      centred = upper;
    else if (lower)
      centred = lower;
  };
  indices(c.sigma_within, c.cp, c.cpk);
  indices(c.sigma_overall, c.pp, c.ppk);
  return c;
}

}  // namespace hilt::db
