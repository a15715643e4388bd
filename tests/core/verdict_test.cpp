#include "core/verdict.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/artifact_kind.hpp"
#include "core/error.hpp"

namespace hilt {
namespace {

using ::testing::HasSubstr;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(Judge, NumericLimitsAreInclusive) {
  EXPECT_EQ(judge(1.0, std::nullopt, std::nullopt, std::nullopt), Verdict::kNone);
  EXPECT_EQ(judge(1.0, 0.0, 2.0, std::nullopt), Verdict::kPass);
  EXPECT_EQ(judge(2.0, 0.0, 2.0, std::nullopt), Verdict::kPass);
  EXPECT_EQ(judge(0.0, 0.0, 2.0, std::nullopt), Verdict::kPass);
  EXPECT_EQ(judge(2.0000001, 0.0, 2.0, std::nullopt), Verdict::kFail);
  EXPECT_EQ(judge(-1.0, 0.0, std::nullopt, std::nullopt), Verdict::kFail);
  EXPECT_EQ(judge(1e9, std::nullopt, 2.0, std::nullopt), Verdict::kFail);
}

TEST(Judge, BooleanLimitsCompareNonZeroWithExpected) {
  EXPECT_EQ(judge(1.0, std::nullopt, std::nullopt, true), Verdict::kPass);
  EXPECT_EQ(judge(0.0, std::nullopt, std::nullopt, true), Verdict::kFail);
  EXPECT_EQ(judge(0.0, std::nullopt, std::nullopt, false), Verdict::kPass);
  EXPECT_EQ(judge(1.0, std::nullopt, std::nullopt, false), Verdict::kFail);
}

TEST(Judge, NaNFailsAnyLimitAndIsDataWithout) {
  EXPECT_EQ(judge(kNaN, std::nullopt, 1.0, std::nullopt), Verdict::kFail);
  EXPECT_EQ(judge(kNaN, -1.0, std::nullopt, std::nullopt), Verdict::kFail);
  EXPECT_EQ(judge(kNaN, std::nullopt, std::nullopt, true), Verdict::kFail);
  EXPECT_EQ(judge(kNaN, std::nullopt, std::nullopt, false), Verdict::kFail);
  EXPECT_EQ(judge(kNaN, std::nullopt, std::nullopt, std::nullopt), Verdict::kNone);
}

TEST(Judge, MarginalBandInsideThePassBandFlagsButPasses) {
  // |x| <= 10 passes, |x| <= 7 is not marginal; bounds inclusive on both bands.
  auto band = [](double x) { return judge(x, -10.0, 10.0, std::nullopt, -7.0, 7.0); };
  EXPECT_EQ(band(0.0), Verdict::kPass);
  EXPECT_EQ(band(7.0), Verdict::kPass);
  EXPECT_EQ(band(-7.0), Verdict::kPass);
  EXPECT_EQ(band(7.5), Verdict::kMarginal);
  EXPECT_EQ(band(-9.99), Verdict::kMarginal);
  EXPECT_EQ(band(10.0), Verdict::kMarginal);
  EXPECT_EQ(band(10.01), Verdict::kFail);
  EXPECT_EQ(band(kNaN), Verdict::kFail);
  // One-sided: only a marginal_high beside a high.
  EXPECT_EQ(judge(0.08, std::nullopt, 0.1, std::nullopt, std::nullopt, 0.05), Verdict::kMarginal);
  EXPECT_EQ(judge(0.04, std::nullopt, 0.1, std::nullopt, std::nullopt, 0.05), Verdict::kPass);
  EXPECT_TRUE(passes(Verdict::kMarginal));
  EXPECT_TRUE(passes(Verdict::kPass));
  EXPECT_FALSE(passes(Verdict::kFail));
  EXPECT_FALSE(passes(Verdict::kNone));
}

TEST(VerdictText, EveryNameRoundTrips) {
  for (const Verdict v : {Verdict::kPass, Verdict::kFail, Verdict::kNone, Verdict::kMarginal})
    EXPECT_EQ(parse_verdict(to_string(v)), v);
  for (const RunStatus s : {RunStatus::kRunning, RunStatus::kPassed, RunStatus::kFailed,
                            RunStatus::kAborted, RunStatus::kError, RunStatus::kInterrupted})
    EXPECT_EQ(parse_run_status(to_string(s)), s);
  for (const StepStatus s :
       {StepStatus::kRunning, StepStatus::kPassed, StepStatus::kFailed, StepStatus::kDone,
        StepStatus::kSkipped, StepStatus::kAborted, StepStatus::kError, StepStatus::kInterrupted})
    EXPECT_EQ(parse_step_status(to_string(s)), s);
}

// The texts are the database's: changing one would orphan every stored record.
TEST(VerdictText, StoredNamesStayAsTheyAre) {
  EXPECT_EQ(to_string(Verdict::kPass), "pass");
  EXPECT_EQ(to_string(Verdict::kNone), "none");
  EXPECT_EQ(to_string(Verdict::kMarginal), "marginal");
  EXPECT_EQ(to_string(RunStatus::kInterrupted), "interrupted");
  EXPECT_EQ(to_string(StepStatus::kDone), "done");
  EXPECT_EQ(to_string(ArtifactKind::kCapture), "capture");
  EXPECT_EQ(to_string(ArtifactKind::kVerifyCapture), "capture-verify");
  EXPECT_EQ(to_string(ArtifactKind::kReport), "report");
}

TEST(VerdictText, UnknownNamesAreInputErrorsListingTheValidOnes) {
  try {
    parse_run_status("PASS");
    FAIL() << "unknown status";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("run status 'PASS'"));
    EXPECT_THAT(e.what(), HasSubstr("interrupted"));
  }
  EXPECT_THROW(parse_verdict("passed"), InputError);
  EXPECT_THROW(parse_step_status(""), InputError);
}

}  // namespace
}  // namespace hilt
