// Limits and verdicts: numeric, boolean, any_of, missing measurements, the run-level rule.
#include "procedures/measurements.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace hilt::procedures {
namespace {

Limit numeric(std::string name, std::optional<double> low, std::optional<double> high) {
  Limit l;
  l.name = std::move(name);
  l.low = low;
  l.high = high;
  return l;
}
Limit boolean(std::string name, bool expected) {
  Limit l;
  l.name = std::move(name);
  l.expected = expected;
  return l;
}

TEST(Measurements, NumericLimitsAreInclusive) {
  const Limit l = numeric("dt_ge_s", -2e-3, 2e-3);
  EXPECT_EQ(judge_value(l, 2e-3), Verdict::kPass);
  EXPECT_EQ(judge_value(l, -2e-3), Verdict::kPass);
  EXPECT_EQ(judge_value(l, 2.0001e-3), Verdict::kFail);
  EXPECT_EQ(judge_value(l, -3e-3), Verdict::kFail);
  EXPECT_EQ(judge_value(l, std::nan("")), Verdict::kFail);
  EXPECT_EQ(judge_value(numeric("x", std::nullopt, 0.1), -5.0), Verdict::kPass);
  EXPECT_EQ(judge_value(numeric("x", std::nullopt, std::nullopt), 1.0), Verdict::kNone);
}

TEST(Measurements, MarginalBandFlagsPassingValuesAndTheRunStillPasses) {
  Limit l = numeric("dt_ge_s", -10e-6, 10e-6);
  l.marginal_low = -7e-6;
  l.marginal_high = 7e-6;
  EXPECT_EQ(judge_value(l, 3e-6), Verdict::kPass);
  EXPECT_EQ(judge_value(l, 8e-6), Verdict::kMarginal);
  EXPECT_EQ(judge_value(l, -9e-6), Verdict::kMarginal);
  EXPECT_EQ(judge_value(l, 11e-6), Verdict::kFail);

  MeasuredSet set;
  set.add(measurement::kDtGe, 8e-6, 1e-7);
  set.add_bool(measurement::kLinear, true);
  const auto judged = judge_all(set, {l, boolean("linear", true)});
  ASSERT_EQ(judged.size(), 2u);
  EXPECT_EQ(judged[0].measurement.verdict, Verdict::kMarginal);
  EXPECT_EQ(judged[0].measurement.marginal_high, 7e-6);
  EXPECT_EQ(judged[1].measurement.verdict, Verdict::kPass);
  EXPECT_EQ(overall(judged), Verdict::kPass);  // marginal passes

  // any_of: marginal when its only passing alternative is marginal, pass when another passes.
  Limit h = numeric("hysteresis_abs_deg", std::nullopt, 1e-4);
  h.marginal_high = 5e-5;
  Limit any;
  any.name = "hysteresis_acceptable";
  any.any_of = {boolean("hysteresis_significant", false), h};
  MeasuredSet hs;
  hs.add_bool(measurement::kHysteresisSignificant, true);
  hs.add(measurement::kHysteresisAbs, 6e-5);
  EXPECT_EQ(judge_all(hs, {any})[0].measurement.verdict, Verdict::kMarginal);
  MeasuredSet clean;
  clean.add_bool(measurement::kHysteresisSignificant, false);
  clean.add(measurement::kHysteresisAbs, 6e-5);
  EXPECT_EQ(judge_all(clean, {any})[0].measurement.verdict, Verdict::kPass);
}

TEST(Measurements, BooleanLimits) {
  EXPECT_EQ(judge_value(boolean("linear", true), 1.0), Verdict::kPass);
  EXPECT_EQ(judge_value(boolean("linear", true), 0.0), Verdict::kFail);
  EXPECT_EQ(judge_value(boolean("hysteresis_significant", false), 0.0), Verdict::kPass);
}

TEST(Measurements, JudgeAllRecordsLimitsThenData) {
  MeasuredSet set;
  set.add(measurement::kDtGe, 3.5e-4, 1e-7);
  set.add(measurement::kRSquared, 0.99999);
  set.add_bool(measurement::kLinear, true);
  const auto judged = judge_all(set, {numeric("dt_ge_s", -2e-3, 2e-3), boolean("linear", true)});
  ASSERT_EQ(judged.size(), 3u);
  EXPECT_EQ(judged[0].measurement.name, "dt_ge_s");
  EXPECT_EQ(judged[0].measurement.verdict, Verdict::kPass);
  EXPECT_DOUBLE_EQ(*judged[0].measurement.high, 2e-3);
  EXPECT_DOUBLE_EQ(*judged[0].measurement.std_error, 1e-7);
  EXPECT_EQ(judged[1].measurement.verdict, Verdict::kPass);
  EXPECT_EQ(judged[2].measurement.name, "r_squared");
  EXPECT_EQ(judged[2].measurement.verdict, Verdict::kNone);
  EXPECT_EQ(overall(judged), Verdict::kPass);
}

TEST(Measurements, MissingMeasurementFailsWithTheReason) {
  MeasuredSet set;
  set.missing_reasons.push_back("gyro_accel: no outer flips");
  const auto judged = judge_all(set, {numeric("dt_ga_s", -2e-3, 2e-3)});
  ASSERT_EQ(judged.size(), 1u);
  EXPECT_EQ(judged[0].measurement.verdict, Verdict::kFail);
  EXPECT_TRUE(std::isnan(judged[0].measurement.value));
  EXPECT_EQ(judged[0].measurement.unit, "s");
  EXPECT_THAT(judged[0].note, ::testing::HasSubstr("no outer flips"));
  EXPECT_EQ(overall(judged), Verdict::kFail);
}

TEST(Measurements, MissingReasonByNameWinsOverTheGeneralOnes) {
  MeasuredSet set;
  set.missing_reasons.push_back("general");
  set.set_missing({measurement::kLinear}, "not checked (one inner rate only)");
  const auto judged = judge_all(set, {boolean("linear", true), numeric("dt_ge_s", -1, 1)});
  EXPECT_EQ(judged[0].note, "not measured: not checked (one inner rate only)");
  EXPECT_EQ(judged[1].note, "not measured: general");
}

TEST(Measurements, AnyOfPassesWhenOneAlternativePasses) {
  Limit hyst;
  hyst.name = "hysteresis_acceptable";
  hyst.any_of = {boolean("hysteresis_significant", false),
                 numeric("hysteresis_abs_deg", std::nullopt, 1e-4)};
  auto judge = [&](bool significant, double abs_deg) {
    MeasuredSet set;
    set.add_bool(measurement::kHysteresisSignificant, significant);
    set.add(measurement::kHysteresisAbs, abs_deg);
    return judge_all(set, {hyst});
  };
  EXPECT_EQ(judge(false, 5e-4)[0].measurement.verdict, Verdict::kPass);  // not significant
  EXPECT_EQ(judge(true, 5e-5)[0].measurement.verdict, Verdict::kPass);   // significant but small
  const auto bad = judge(true, 2e-3);
  EXPECT_EQ(bad[0].measurement.verdict, Verdict::kFail);
  EXPECT_EQ(bad[0].measurement.name, "hysteresis_acceptable");
  EXPECT_EQ(bad[0].measurement.value, 0.0);
  EXPECT_EQ(bad[0].measurement.expected, true);
  // The alternatives' values are still recorded, as data.
  ASSERT_EQ(bad.size(), 3u);
  EXPECT_EQ(bad[1].measurement.verdict, Verdict::kNone);
}

TEST(Measurements, OverallOfDataOnlyIsNone) {
  MeasuredSet set;
  set.add(measurement::kRSquared, 1.0);
  EXPECT_EQ(overall(judge_all(set, {})), Verdict::kNone);
}

}  // namespace
}  // namespace hilt::procedures
