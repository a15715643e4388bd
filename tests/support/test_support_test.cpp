// The tests' own helpers, tested: child processes (exit codes, output, signals, reaping),
// eventually, the standard-error matcher, TempDir and the reference samples.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <cerrno>
#include <fstream>

#include "tests/support/child_process.hpp"
#include "tests/support/eventually.hpp"
#include "tests/support/reference_samples.hpp"
#include "tests/support/std_errors_matcher.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt::testing {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

TEST(ChildProcess, ExitCodeAndBothStreams) {
  ChildProcess p({"sh", "-c", "echo one; echo two >&2; exit 3"});
  EXPECT_EQ(p.wait(10s), 3);
  EXPECT_EQ(p.out(), "one\n");
  EXPECT_EQ(p.err(), "two\n");
}

TEST(ChildProcess, ReadLineWhileRunningThenASignalEndsIt) {
  ChildProcess p({"sh", "-c", "echo first; echo second; exec sleep 60"});
  EXPECT_EQ(p.read_line(10s), "first");
  EXPECT_EQ(p.read_line(10s), "second");
  EXPECT_EQ(p.read_line(50ms), std::nullopt);  // nothing more, still running
  EXPECT_EQ(p.wait(50ms), std::nullopt);
  p.signal(SIGTERM);
  EXPECT_EQ(p.wait(10s), 128 + SIGTERM);
}

TEST(ChildProcess, ReadAllReturnsWhatReadLineLeft) {
  ChildProcess p("sh", {"-c", "echo a; echo b; echo c"});  // program, then its arguments
  EXPECT_EQ(p.read_line(10s), "a");
  EXPECT_EQ(p.read_all(10s), "b\nc\n");
  EXPECT_EQ(p.wait(10s), 0);
}

TEST(ChildProcess, MergedStderrAndIgnoredSigint) {
  // `kill -INT $$`: the shell signals itself; ignored, it carries on.
  ChildProcess ignoring({"sh", "-c", "kill -INT $$; echo survived >&2"},
                        {.merge_stderr = true, .ignore_sigint = true});
  EXPECT_EQ(ignoring.wait(10s), 0);
  EXPECT_EQ(ignoring.out(), "survived\n");
  ChildProcess defaulting({"sh", "-c", "kill -INT $$; echo survived"});
  EXPECT_EQ(defaulting.wait(10s), 128 + SIGINT);
  EXPECT_EQ(defaulting.out(), "");
}

TEST(ChildProcess, EnvironmentAndWorkingDirectory) {
  TempDir dir;
  ChildProcess p({"sh", "-c", "echo \"$HILT_TEST_VALUE\"; pwd"},
                 {.env = {"HILT_TEST_VALUE=42"}, .cwd = dir.path()});
  EXPECT_EQ(p.wait(10s), 0);
  EXPECT_EQ(p.out(), "42\n" + std::filesystem::canonical(dir.path()).string() + "\n");
}

TEST(ChildProcess, AChattyChildDoesNotBlockOnAFullPipe) {
  ChildProcess p({"head", "-c", "3000000", "/dev/zero"});  // far more than a pipe holds
  EXPECT_EQ(p.wait(30s), 0);
  EXPECT_EQ(p.out().size(), 3000000u);
}

TEST(ChildProcess, MissingProgramIsAnErrorNamingIt) {
  EXPECT_THAT([] { ChildProcess p({"hilt-no-such-program"}); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("hilt-no-such-program")));
  EXPECT_THAT([] { ChildProcess p({"/nonexistent/hilt"}); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("/nonexistent/hilt")));
  EXPECT_TRUE(program_on_path("sh"));
  EXPECT_FALSE(program_on_path("hilt-no-such-program"));
}

TEST(ChildProcess, DestructorKillsAndReapsARunningChild) {
  pid_t pid = -1;
  {
    ChildProcess p({"sleep", "60"});
    pid = p.pid();
    ASSERT_EQ(::kill(pid, 0), 0);  // running
  }
  errno = 0;
  EXPECT_EQ(::kill(pid, 0), -1);  // gone, and reaped (a zombie would still accept signal 0)
  EXPECT_EQ(errno, ESRCH);
}

TEST(RunProgram, ResultAndTimeout) {
  const ProgramResult ok = run_program({"sh", "-c", "echo out; echo err >&2; exit 2"});
  EXPECT_EQ(ok.exit_code, 2);
  EXPECT_EQ(ok.out, "out\n");
  EXPECT_EQ(ok.err, "err\n");
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(run_program({"sleep", "60"}, 100ms).exit_code, -1);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 10s);
}

TEST(Eventually, SucceedsAsSoonAsTheConditionHolds) {
  int calls = 0;
  EXPECT_TRUE(eventually([&] { return ++calls == 3; }, 10s, 1ms));
  EXPECT_EQ(calls, 3);
}

TEST(Eventually, FailsAfterTheTimeoutSayingSo) {
  const auto t0 = std::chrono::steady_clock::now();
  const ::testing::AssertionResult r = eventually([] { return false; }, 50ms);
  EXPECT_FALSE(r);
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 50ms);
  EXPECT_THAT(r.message(), HasSubstr("within 50 ms"));
}

TEST(IsWithinStdErrors, MatchesWithinKAndExplainsInStandardErrors) {
  EXPECT_THAT(3.5e-4 + 2.9e-7, IsWithinStdErrors(3.5e-4, 1e-7, 3));
  EXPECT_THAT(3.5e-4 - 2.9e-7, IsWithinStdErrors(3.5e-4, 1e-7, 3));
  EXPECT_THAT(3.5e-4 + 4.5e-7, Not(IsWithinStdErrors(3.5e-4, 1e-7, 3)));
  EXPECT_THAT(3.5e-4 + 4.5e-7, IsWithinStdErrors(3.5e-4, 1e-7, 3, 2e-7));  // with a floor
  const ::testing::Matcher<double> m = IsWithinStdErrors(3.5e-4, 1e-7, 3);
  EXPECT_EQ(::testing::DescribeMatcher<double>(m),
            "is within 3 standard errors (1e-07) of 0.00035");
  ::testing::StringMatchResultListener listener;
  EXPECT_FALSE(m.MatchAndExplain(3.5e-4 + 4.5e-7, &listener));
  EXPECT_THAT(listener.str(), HasSubstr("4.5 standard errors"));
}

TEST(IsWithinStdErrors, NanOrNegativeStandardErrorNeverMatches) {
  EXPECT_THAT(1.0, Not(IsWithinStdErrors(1.0, std::nan(""), 3)));
  EXPECT_THAT(1.0, Not(IsWithinStdErrors(1.0, -1.0, 3)));
  EXPECT_THAT(std::nan(""), Not(IsWithinStdErrors(1.0, 1.0, 3)));
}

TEST(TempDir, ExistsAndIsRemovedWithItsFiles) {
  std::filesystem::path path;
  {
    TempDir dir("hilt-support-test");
    path = dir.path();
    std::ofstream(dir.file("a.txt")) << "x";
    ASSERT_TRUE(std::filesystem::exists(dir.file("a.txt")));
    EXPECT_THAT(path.filename().string(), ::testing::StartsWith("hilt-support-test-"));
  }
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(ReferenceSamples, AllThreeCapturesWithTheirTruthAreInTheBuildTree) {
  EXPECT_EQ(std::filesystem::file_size(reference_sample("faults-12dps.rins")), 2622450u);
  EXPECT_EQ(std::filesystem::file_size(reference_sample("grade-6-12.rins")), 7409520u);
  EXPECT_EQ(std::filesystem::file_size(reference_sample("ideal-paper-1-6-12-steps1-2.rins")),
            17093880u);
  EXPECT_EQ(reference_truth("grade-6-12").at("icd"), "RINS-SER-1");
  EXPECT_TRUE(std::filesystem::exists(reference_sample("README.md")));
  EXPECT_THAT([] { reference_sample("none.rins"); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("none.rins is missing")));
}

}  // namespace
}  // namespace hilt::testing
