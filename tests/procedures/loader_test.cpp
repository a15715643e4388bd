// Procedure files: the shipped ones load; every kind of bad input names FILE:LINE:COL and what.
#include "procedures/loader.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "procedures/measurements.hpp"

namespace hilt::procedures {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

// Parses `text` and returns the problems (empty when it validates).
std::vector<std::string> problems_of(
    const std::string& text, const turntable::StationLimits& limits = turntable::tt_mb_1_limits()) {
  try {
    parse_procedure(text, "p.yaml", limits);
  } catch (const InputFileError& e) {
    return e.problems();
  }
  return {};
}

const char* const kMinimal = R"(procedure: t
version: "1"
steps:
  - wait: {duration_s: 3}
)";

TEST(Loader, ShippedFilesValidate) {
  for (const std::string& name : builtin_procedure_names()) {
    SCOPED_TRACE(name);
    const Procedure p = resolve_procedure(name);
    // acceptance-1.0 is the acceptance procedure's version 1.0, kept built in.
    if (name == "acceptance-1.0") {
      EXPECT_EQ(p.name, "acceptance");
      EXPECT_EQ(p.version, "1.0");
    } else {
      EXPECT_EQ(p.name, name);
      EXPECT_EQ(p.version, name == "acceptance" ? "1.1" : "1.0");
    }
    EXPECT_EQ(p.sha256.size(), 64u);
    EXPECT_FALSE(p.steps.empty());
    // The built-in text is the file in procedures/files/, byte for byte.
    std::ifstream in(std::string(HILT_SOURCE_DIR) + "/procedures/files/" + name + ".yaml");
    std::string file((std::istreambuf_iterator<char>(in)), {});
    EXPECT_EQ(p.text, file);
  }
}

TEST(Loader, Acceptance10HasTheIssueLimits) {
  const Procedure p = resolve_procedure("acceptance-1.0");
  ASSERT_EQ(p.steps.size(), 7u);
  const auto& scheme = std::get<SchemeStep>(p.steps[2].params).scheme;
  EXPECT_THAT(scheme.inner_rates_dps, ElementsAre(1.0, 6.0, 12.0));
  EXPECT_EQ(scheme.cycles, 4);
  const auto& estimate = std::get<EstimateStep>(p.steps[3].params);
  ASSERT_EQ(estimate.limits.size(), 7u);
  EXPECT_EQ(estimate.limits[0].name, "frame_loss_pct");
  EXPECT_DOUBLE_EQ(*estimate.limits[0].high, 0.1);
  EXPECT_DOUBLE_EQ(*estimate.limits[1].high, 0.01);
  EXPECT_DOUBLE_EQ(*estimate.limits[2].low, -2e-3);
  EXPECT_DOUBLE_EQ(*estimate.limits[2].high, 2e-3);
  EXPECT_EQ(estimate.limits[4].expected, true);
  ASSERT_EQ(estimate.limits[5].any_of.size(), 2u);
  EXPECT_EQ(estimate.limits[5].any_of[0].expected, false);
  EXPECT_DOUBLE_EQ(*estimate.limits[5].any_of[1].high, 1e-4);
  const auto& verify = std::get<VerifyStep>(p.steps[5].params);
  EXPECT_DOUBLE_EQ(*verify.limits[2].high, 10e-6);
  EXPECT_DOUBLE_EQ(*verify.limits[3].high, 20e-6);
  EXPECT_EQ(p.steps[2].pos.line, 17);
  EXPECT_EQ(p.steps[2].pos.column, 5);
}

// Version 1.1: the same steps and limits, the scheme precision-targeted.
TEST(Loader, Acceptance11IsTheTargetedSchemeWithTheSameLimits) {
  const Procedure p = resolve_procedure("acceptance");
  const Procedure old = resolve_procedure("acceptance-1.0");
  ASSERT_EQ(p.steps.size(), old.steps.size());
  const auto& scheme = std::get<SchemeStep>(p.steps[2].params).scheme;
  EXPECT_THAT(scheme.inner_rates_dps, ElementsAre(1.0, 6.0, 12.0));
  ASSERT_TRUE(scheme.targeted());
  ASSERT_EQ(scheme.target_stderr.size(), 2u);
  EXPECT_EQ(scheme.target_stderr[0].measurement, "dt_ge_s");
  EXPECT_DOUBLE_EQ(scheme.target_stderr[0].max_stderr, 0.5e-6);
  EXPECT_EQ(scheme.target_stderr[1].measurement, "dt_ga_s");
  EXPECT_DOUBLE_EQ(scheme.target_stderr[1].max_stderr, 4e-6);
  EXPECT_EQ(scheme.max_cycles, 4);
  const auto& limits = std::get<EstimateStep>(p.steps[3].params).limits;
  const auto& old_limits = std::get<EstimateStep>(old.steps[3].params).limits;
  ASSERT_EQ(limits.size(), old_limits.size());
  for (std::size_t i = 0; i < limits.size(); ++i) {
    EXPECT_EQ(limits[i].name, old_limits[i].name);
    EXPECT_EQ(limits[i].low, old_limits[i].low);
    EXPECT_EQ(limits[i].high, old_limits[i].high);
  }
  EXPECT_EQ(std::get<VerifyStep>(p.steps[5].params).limits.size(),
            std::get<VerifyStep>(old.steps[5].params).limits.size());
}

TEST(Loader, TargetedSchemeFieldsAreChecked) {
  const std::string head = "procedure: t\nversion: 1\nsteps:\n  - scheme:\n";
  EXPECT_THAT(problems_of(head + "      target_stderr: {dt_ge_s: 1.0e-6}\n"),
              ElementsAre(HasSubstr("p.yaml:5:7: steps[0] (scheme) needs the field 'max_cycles'")));
  EXPECT_THAT(problems_of(head + "      max_cycles: 3\n"),
              ElementsAre(HasSubstr("p.yaml:5:19: steps[0] (scheme).max_cycles goes with "
                                    "target_stderr")));
  EXPECT_THAT(problems_of(head + "      target_stderr: {dt_gee_s: 1.0e-6}\n      max_cycles: 3\n"),
              ElementsAre(HasSubstr("unknown field 'dt_gee_s'")));
  EXPECT_THAT(problems_of(head + "      target_stderr: {dt_ge_s: 1.0e-6}\n      max_cycles: 3\n"
                                 "      cycles: 2\n"),
              ElementsAre(HasSubstr("cycles and target_stderr exclude each other")));
  EXPECT_THAT(problems_of(head + "      target_stderr: {dt_ga_s: -1}\n      max_cycles: 3\n"),
              ElementsAre(HasSubstr("target_stderr.dt_ga_s")));
  EXPECT_THAT(problems_of(head + "      target_stderr: {dt_ga_s: 1.0e-6}\n      max_cycles: 3\n"
                                 "  - scheme: {inner_rate_dps: 6}\n  - estimate: {}\n"),
              ElementsAre(HasSubstr("must be the only scheme before its estimate step")));
}

TEST(Loader, MinimalDefaultsAndNames) {
  const Procedure p = parse_procedure(kMinimal, "p.yaml");
  ASSERT_EQ(p.steps.size(), 1u);
  EXPECT_EQ(p.steps[0].name, "wait");
  EXPECT_DOUBLE_EQ(std::get<WaitStep>(p.steps[0].params).duration_s, 3.0);
}

TEST(Loader, UnknownStepType) {
  EXPECT_THAT(problems_of("procedure: t\nversion: 1\nsteps:\n  - wiat: {duration_s: 3}\n"),
              ElementsAre(HasSubstr("p.yaml:4:5: unknown step type 'wiat' (known: ")));
}

TEST(Loader, UnknownFieldNamesTheKnownOnes) {
  const auto problems =
      problems_of("procedure: t\nversion: 1\nsteps:\n  - wait: {duration_s: 3, durationn: 4}\n");
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_THAT(problems[0], HasSubstr("p.yaml:4:27: unknown field 'durationn' in steps[0] (wait)"));
  EXPECT_THAT(problems[0], HasSubstr("known: duration_s, name"));
}

TEST(Loader, MissingField) {
  EXPECT_THAT(problems_of("procedure: t\nversion: 1\nsteps:\n  - wait: {}\n"),
              ElementsAre(HasSubstr("p.yaml:4:11: steps[0] (wait) needs the field 'duration_s'")));
  EXPECT_THAT(problems_of("procedure: t\nsteps:\n  - wait: {duration_s: 1}\n"),
              ElementsAre(HasSubstr("the procedure needs the field 'version'")));
}

TEST(Loader, MistypedField) {
  EXPECT_THAT(problems_of("procedure: t\nversion: 1\nsteps:\n  - wait: {duration_s: ten}\n"),
              ElementsAre("p.yaml:4:24: steps[0] (wait).duration_s must be a number, not 'ten'"));
  EXPECT_THAT(problems_of("procedure: t\nversion: 1\nsteps:\n  - attitude: {enu: maybe}\n"),
              ElementsAre(HasSubstr("p.yaml:4:21: steps[0] (attitude).enu must be true or false")));
}

TEST(Loader, ValueOutsideTheIcdRange) {
  const auto problems = problems_of(
      "procedure: t\nversion: 1\nsteps:\n  - scheme:\n      inner_rates_dps: [1, 90]\n"
      "      cycles: 2.5\n");
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_EQ(problems[0],
            "p.yaml:5:28: steps[0] (scheme).inner_rates_dps[1] = 90 deg/s is outside 0.1 .. 60 "
            "deg/s (ICD SET_SCHEME)");
  EXPECT_EQ(problems[1], "p.yaml:6:15: steps[0] (scheme).cycles must be a whole number, not '2.5'");
}

TEST(Loader, ValueBeyondTheStationLimits) {
  turntable::StationLimits tight = turntable::tt_mb_1_limits();
  tight.axes[0].max_rate_dps = 50;
  const auto problems = problems_of(
      "procedure: t\nversion: 1\nsteps:\n  - attitude: {enu: true, max_rate_dps: 80}\n", tight);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0],
            "p.yaml:4:41: steps[0] (attitude).max_rate_dps = 80 deg/s exceeds the station's "
            "outer-axis limit of 50 deg/s");
  // The same file passes with the reference table's limits.
  EXPECT_TRUE(
      problems_of("procedure: t\nversion: 1\nsteps:\n  - attitude: {enu: true, max_rate_dps: 80}\n")
          .empty());
}

TEST(Loader, LimitsAreChecked) {
  const std::string head =
      "procedure: t\nversion: 1\nsteps:\n  - scheme: {}\n  - estimate:\n      limits:\n";
  EXPECT_THAT(problems_of(head + "        - {measurement: dt_gee_s, max_abs: 1}\n"),
              ElementsAre(HasSubstr("p.yaml:7:25: steps[1] (estimate).limits[0]: unknown "
                                    "measurement 'dt_gee_s'")));
  EXPECT_THAT(problems_of(head + "        - {measurement: linear, high: 1}\n"),
              ElementsAre(HasSubstr("linear is true/false: use 'expected: true'"),
                          HasSubstr("linear needs 'expected: true'")));
  EXPECT_THAT(problems_of(head + "        - {measurement: dt_ge_s}\n"),
              ElementsAre(HasSubstr("p.yaml:7:11: steps[1] (estimate).limits[0]: dt_ge_s needs "
                                    "low, high or max_abs")));
  EXPECT_THAT(problems_of(head + "        - {measurement: dt_ge_s, low: 2, high: 1}\n"),
              ElementsAre(HasSubstr("low is above high")));
  EXPECT_THAT(
      problems_of(head + "        - {name: h, any_of: [{measurement: linear, expected: true}]}\n"),
      ElementsAre(HasSubstr("any_of must be a list of at least two limits")));
}

TEST(Loader, StepOrderIsChecked) {
  EXPECT_THAT(problems_of("procedure: t\nversion: 1\nsteps:\n  - estimate: {}\n"),
              ElementsAre(HasSubstr("p.yaml:4:5: estimate needs a scheme step before it")));
  EXPECT_THAT(problems_of("procedure: t\nversion: 1\nsteps:\n  - compensate:\n"),
              ElementsAre(HasSubstr("compensate needs an estimate step before it")));
  EXPECT_THAT(problems_of("procedure: t\nversion: 1\nsteps:\n  - verify: {}\n"),
              ElementsAre(HasSubstr("verify needs a compensate step before it")));
}

TEST(Loader, EveryProblemIsReported) {
  const auto problems = problems_of(
      "procedure: t\nversion: 1\nbogus: 1\nsteps:\n  - wait: {}\n  - fly: {}\n  - prompt: {}\n");
  ASSERT_EQ(problems.size(), 4u);
  EXPECT_THAT(problems[0], HasSubstr("p.yaml:3:1: unknown field 'bogus' in the procedure"));
  EXPECT_THAT(problems[1], HasSubstr("p.yaml:5:11:"));
  EXPECT_THAT(problems[2], HasSubstr("p.yaml:6:5: unknown step type 'fly'"));
  EXPECT_THAT(problems[3], HasSubstr("p.yaml:7:13: steps[2] (prompt) needs the field 'message'"));
}

TEST(Loader, ThreeProblemsOnThreeLinesComeInFileOrderWithACount) {
  turntable::StationLimits tight = turntable::tt_mb_1_limits();
  tight.axes[0].max_rate_dps = 50;
  // Found in the order 5, 6, 4: the step order is checked after every step is read.
  const std::string text =
      "procedure: t\nversion: 1\nsteps:\n  - estimate: {}\n  - wait: {duration_s: -1}\n"
      "  - attitude: {enu: true, max_rate_dps: 80}\n";
  try {
    parse_procedure(text, "p.yaml", tight);
    FAIL() << "no error";
  } catch (const InputFileError& e) {
    EXPECT_STREQ(
        e.what(),
        "p.yaml:4:5: estimate needs a scheme step before it (nothing captured to analyse)\n"
        "p.yaml:5:24: steps[1] (wait).duration_s = -1 s is outside 0 .. 86400 s\n"
        "p.yaml:6:41: steps[2] (attitude).max_rate_dps = 80 deg/s exceeds the station's "
        "outer-axis limit of 50 deg/s\n"
        "3 problems in p.yaml");
  }
}

TEST(Loader, StepWithoutFieldsIsNamedAtItsType) {
  EXPECT_THAT(
      problems_of("procedure: t\nversion: 1\nsteps:\n  - wait:\n  - prompt: {message: hi}\n"),
      ElementsAre("p.yaml:4:5: steps[0] (wait) needs the field 'duration_s'"));
}

TEST(Loader, DuplicateFieldIsAProblem) {
  EXPECT_THAT(
      problems_of("procedure: t\nversion: 1\nsteps:\n  - wait: {duration_s: 3, duration_s: 4}\n"),
      ElementsAre("p.yaml:4:27: duplicate field 'duration_s' in steps[0] (wait)"));
}

TEST(Loader, YamlSyntaxError) {
  EXPECT_THAT(problems_of("procedure: t\nversion: 1\nsteps:\n  - wait: {duration_s: 3\n"),
              ElementsAre(HasSubstr("p.yaml:5:1: YAML syntax:")));
}

TEST(Loader, MissingFileAndUnknownBuiltin) {
  EXPECT_THROW(load_procedure("/nonexistent/x.yaml"), hilt::InputError);
  try {
    resolve_procedure("acceptanse");
    FAIL();
  } catch (const hilt::InputError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("built-in: acceptance, acceptance-1.0, characterisation, ci-acceptance"));
  }
}

TEST(Loader, ShaIsOfTheExactText) {
  const Procedure a = parse_procedure(kMinimal, "a");
  const Procedure b = parse_procedure(std::string(kMinimal) + "# comment\n", "b");
  EXPECT_EQ(a.text, kMinimal);
  EXPECT_NE(a.sha256, b.sha256);
  // sha256 of "" is known; of the text it must be a stable 64-digit hex
  EXPECT_EQ(a.sha256, parse_procedure(kMinimal, "c").sha256);
}

}  // namespace
}  // namespace hilt::procedures
