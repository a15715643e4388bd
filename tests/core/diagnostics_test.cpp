// Diagnostics: every problem of a file, in file order, one FILE:LINE:COL a line, then a count.
#include "core/diagnostics.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace hilt {
namespace {

using ::testing::ElementsAre;

TEST(Diagnostics, NoProblemThrowsNothing) {
  const Diagnostics d("a.yaml");
  EXPECT_TRUE(d.empty());
  EXPECT_NO_THROW(d.throw_if_any());
}

TEST(Diagnostics, ProblemsComeInFileOrderThenACount) {
  Diagnostics d("a.yaml");
  d.add({12, 3}, "third");
  d.add({2, 9}, "second");
  d.add({2, 1}, "first");
  d.add({}, "no position");
  ASSERT_EQ(d.size(), 4u);
  try {
    d.throw_if_any();
    FAIL() << "no error";
  } catch (const InputFileError& e) {
    EXPECT_EQ(e.source(), "a.yaml");
    EXPECT_THAT(e.problems(), ElementsAre("a.yaml: no position", "a.yaml:2:1: first",
                                          "a.yaml:2:9: second", "a.yaml:12:3: third"));
    EXPECT_STREQ(e.what(),
                 "a.yaml: no position\na.yaml:2:1: first\na.yaml:2:9: second\n"
                 "a.yaml:12:3: third\n4 problems in a.yaml");
  }
}

TEST(Diagnostics, ProblemsAtOnePositionKeepTheirOrder) {
  Diagnostics d("b.yaml");
  d.add({5, 5}, "found first");
  d.add({5, 5}, "found second");
  try {
    d.throw_if_any();
    FAIL() << "no error";
  } catch (const InputError& e) {  // an InputFileError is an InputError: exit code 2
    EXPECT_STREQ(e.what(),
                 "b.yaml:5:5: found first\nb.yaml:5:5: found second\n2 problems in b.yaml");
  }
}

TEST(Diagnostics, OneProblemIsCountedInTheSingular) {
  Diagnostics d("c.yaml");
  d.add({1, 1}, "only");
  EXPECT_THROW(
      {
        try {
          d.throw_if_any();
        } catch (const InputFileError& e) {
          EXPECT_STREQ(e.what(), "c.yaml:1:1: only\n1 problem in c.yaml");
          throw;
        }
      },
      InputFileError);
}

}  // namespace
}  // namespace hilt
