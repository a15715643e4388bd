// Control-chart rules and capability: series built to trip each rule exactly once (center 0,
// sigma 1, values in sigmas), a filler that trips none, windows that never span a baseline's
// edge, and capability indices computed here independently.
#include "db/control_rules.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"

namespace hilt::db {
namespace {

using Series = std::vector<double>;

// In control for every rule of both sets: within +-2 sigma, no run of 9 (or 8) on one side, no 6
// in one direction, no 14 alternating, no 15 within 1 sigma, no 4 of 5 beyond 1 sigma.
Series filler(int repeats) {
  Series s;
  for (int i = 0; i < repeats; ++i) s.insert(s.end(), {0.5, 1.5, -0.5, -1.5});
  return s;
}

// 12 filler points, the pattern, 12 filler points.
Series with_pattern(const Series& pattern) {
  Series s = filler(3);
  s.insert(s.end(), pattern.begin(), pattern.end());
  const Series tail = filler(3);
  s.insert(s.end(), tail.begin(), tail.end());
  return s;
}

std::vector<std::string> rules_found(const Series& s, RuleSet rules) {
  std::vector<std::string> ids;
  for (const Violation& v : find_violations(s, 0, s.size(), 0.0, 1.0, rules)) ids.push_back(v.rule);
  return ids;
}

struct Case {
  std::string rule;
  Series pattern;
  std::size_t signal;  // index of the first point the rule may flag (the filler is 12 points)
};

void expect_trips_exactly_once(RuleSet rules, const Case& c) {
  SCOPED_TRACE(c.rule);
  const Series s = with_pattern(c.pattern);
  const std::vector<Violation> found = find_violations(s, 0, s.size(), 0.0, 1.0, rules);
  ASSERT_EQ(found.size(), 1u) << ::testing::PrintToString(rules_found(s, rules));
  EXPECT_EQ(found[0].rule, c.rule);
  EXPECT_EQ(found[0].signal, c.signal);
  EXPECT_FALSE(found[0].points.empty());
  EXPECT_LE(found[0].points.front(), c.signal);
}

TEST(ControlRules, TheFillerTripsNothing) {
  EXPECT_TRUE(rules_found(filler(10), RuleSet::kWesternElectric).empty());
  EXPECT_TRUE(rules_found(filler(10), RuleSet::kNelson).empty());
  EXPECT_TRUE(rules_found(with_pattern({3.5}), RuleSet::kNone).empty());
}

TEST(ControlRules, EachWesternElectricRuleTripsExactlyOnce) {
  const std::vector<Case> cases = {
      {"WE1", {3.5}, 12},
      {"WE2", {2.5, 0.2, 2.5}, 14},
      {"WE3", {1.5, 1.5, 0.5, 1.5, 1.5}, 16},
      // 8 above the center line (and the filler's next two: one violation of 10 points).
      {"WE4", {0.5, 0.6, 0.4, 0.5, 0.6, 0.4, 0.5, 0.6}, 19},
  };
  for (const Case& c : cases) expect_trips_exactly_once(RuleSet::kWesternElectric, c);
  const Series we4 = with_pattern(cases[3].pattern);
  const std::vector<Violation> v =
      find_violations(we4, 0, we4.size(), 0, 1, RuleSet::kWesternElectric);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].points.size(), 10u);
  EXPECT_EQ(v[0].points.front(), 12u);
  EXPECT_EQ(v[0].points.back(), 21u);
}

TEST(ControlRules, EachNelsonRuleTripsExactlyOnce) {
  const std::vector<Case> cases = {
      {"N1", {3.5}, 12},
      {"N2", {0.5, 0.6, 0.4, 0.5, 0.6, 0.4, 0.5, 0.6, 0.4}, 20},
      // With the filler's -1.5 before it, 7 points rise: the first 6 end at index 16.
      {"N3", {-0.9, -0.5, -0.1, 0.3, 0.7, 0.9}, 16},
      // From the filler's -0.5 at index 10 the directions alternate: 14 points end at 23.
      {"N4", {0.5, -1.2, 0.5, -1.2, 0.5, -1.2, 0.5, -1.2, 0.5, -1.2, 0.5, -1.2, 0.5, -1.2}, 23},
      {"N5", {2.5, 0.2, 2.5}, 14},
      {"N6", {1.5, 1.5, 0.5, 1.5, 1.5}, 16},
      {"N7", {0.5, 0.2, -0.3, -0.6, 0.1, 0.6, 0.3, -0.2, -0.5, 0.4, 0.7, 0.2, -0.4, -0.7, 0.3}, 26},
      // With the filler's -1.5 before it: 9 points beyond 1 sigma on both sides.
      {"N8", {1.5, 1.2, -1.5, -1.2, 1.5, 1.2, -1.5, -1.2}, 18},
  };
  for (const Case& c : cases) expect_trips_exactly_once(RuleSet::kNelson, c);
}

TEST(ControlRules, WindowsStayInsideTheRangeJudged) {
  // 8 points above the line, split 4 | 4 by a baseline edge: no WE4 either side.
  const Series s = {0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5};
  EXPECT_EQ(find_violations(s, 0, 8, 0, 1, RuleSet::kWesternElectric).size(), 1u);
  EXPECT_TRUE(find_violations(s, 0, 4, 0, 1, RuleSet::kWesternElectric).empty());
  EXPECT_TRUE(find_violations(s, 4, 8, 0, 1, RuleSet::kWesternElectric).empty());
  // A sigma of 0 has no zones: nothing is judged.
  const Series flat = {5.0, 5.0, 9.0};
  EXPECT_TRUE(find_violations(flat, 0, 3, 5.0, 0.0, RuleSet::kNelson).empty());
}

TEST(ControlRules, TwoSeparateShiftsAreTwoViolations) {
  Series s = with_pattern({3.5});
  s[20] = -3.5;
  const std::vector<Violation> v = find_violations(s, 0, s.size(), 0, 1, RuleSet::kWesternElectric);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0].points, std::vector<std::size_t>{12});
  EXPECT_EQ(v[1].points, std::vector<std::size_t>{20});
}

TEST(ControlRules, RuleSetNames) {
  EXPECT_EQ(parse_rule_set("we"), RuleSet::kWesternElectric);
  EXPECT_EQ(parse_rule_set("nelson"), RuleSet::kNelson);
  EXPECT_EQ(parse_rule_set("none"), RuleSet::kNone);
  EXPECT_EQ(rules_of(RuleSet::kWesternElectric).size(), 4u);
  EXPECT_EQ(rules_of(RuleSet::kNelson).size(), 8u);
  try {
    parse_rule_set("westinghouse");
    ADD_FAILURE() << "must throw";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(),
                ::testing::HasSubstr("--rules westinghouse: unknown rule set (valid: we"));
  }
}

TEST(Capability, ClosedFormOnOneToFive) {
  // Moving ranges all 1: within sigma 1/1.128; sample sd sqrt(2.5); mean 3 centred in [0, 6].
  const Series one_to_five = {1.0, 2.0, 3.0, 4.0, 5.0};
  const Capability c = capability(one_to_five, 0.0, 6.0);
  EXPECT_EQ(c.n, 5u);
  EXPECT_DOUBLE_EQ(c.mean, 3.0);
  EXPECT_DOUBLE_EQ(c.sigma_within, 1.0 / 1.128);
  EXPECT_DOUBLE_EQ(c.sigma_overall, std::sqrt(2.5));
  EXPECT_NEAR(*c.cp, 1.128, 1e-12);
  EXPECT_NEAR(*c.cpk, 1.128, 1e-12);
  EXPECT_NEAR(*c.pp, 1.0 / std::sqrt(2.5), 1e-12);
  EXPECT_NEAR(*c.ppk, 1.0 / std::sqrt(2.5), 1e-12);
}

TEST(Capability, AgreesWithAnIndependentComputationAndOneSidedLimits) {
  const Series x = {3.1e-6, 2.7e-6, 3.6e-6, 2.9e-6, 3.3e-6, 3.8e-6, 2.6e-6, 3.0e-6, 3.4e-6, 3.2e-6};
  const double lsl = -10e-6, usl = 10e-6;
  // Independently: sums of squares (not deviations) and moving ranges written out.
  double sum = 0, sum_sq = 0, mr = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sum += x[i];
    sum_sq += x[i] * x[i];
    if (i) mr += std::fabs(x[i] - x[i - 1]);
  }
  const double n = static_cast<double>(x.size());
  const double mean = sum / n;
  const double sd = std::sqrt((sum_sq - n * mean * mean) / (n - 1));
  const double within = mr / (n - 1) / 1.128;
  const Capability c = capability(x, lsl, usl);
  EXPECT_NEAR(c.sigma_overall, sd, 1e-15);
  EXPECT_NEAR(c.sigma_within, within, 1e-15);
  EXPECT_NEAR(*c.cp, (usl - lsl) / (6 * within), 1e-9);
  EXPECT_NEAR(*c.cpk, (usl - mean) / (3 * within), 1e-9);  // the mean is above 0: USL is nearer
  EXPECT_NEAR(*c.pp, (usl - lsl) / (6 * sd), 1e-9);
  EXPECT_NEAR(*c.ppk, (usl - mean) / (3 * sd), 1e-9);
  // One limit: no Cp/Pp, Cpk/Ppk of that side.
  const Capability upper = capability(x, std::nullopt, 0.1);
  EXPECT_FALSE(upper.cp);
  EXPECT_FALSE(upper.pp);
  EXPECT_NEAR(*upper.cpk, (0.1 - mean) / (3 * within), 1e-6);
  const Capability lower = capability(x, 0.0, std::nullopt);
  EXPECT_NEAR(*lower.ppk, mean / (3 * sd), 1e-9);
  // Too few points, or no spread: nothing computed.
  const Series one = {1.0}, same = {1.0, 1.0, 1.0};
  EXPECT_FALSE(capability(one, 0.0, 2.0).cp);
  EXPECT_FALSE(capability(same, 0.0, 2.0).cpk);
}

}  // namespace
}  // namespace hilt::db
