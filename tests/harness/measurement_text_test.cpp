#include "harness/report/measurement_text.hpp"

#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <limits>

namespace hilt::report {
namespace {

TEST(FormatNumber, ShortestTextReadsBackTheSameDouble) {
  for (const double v : {3.5e-4, 0.1, -2e-3, 1.0 / 3.0, 720000.0, 5e-324, 1.7976931348623157e308}) {
    const std::string text = format_number(v);
    double back = 0;
    std::from_chars(text.data(), text.data() + text.size(), back);
    EXPECT_EQ(back, v) << text;
  }
  EXPECT_EQ(format_number(3.5e-4), "0.00035");
  EXPECT_EQ(format_number(1e-5), "1e-05");
}

TEST(FormatNumber, SignificantDigitsAsPrintfG) {
  EXPECT_EQ(format_number(0.000350123, 4), "0.0003501");
  EXPECT_EQ(format_number(1.861e-05, 4), "1.861e-05");
  EXPECT_EQ(format_number(0.5, 6), "0.5");
  EXPECT_EQ(format_number(1.1e-7, 2), "1.1e-07");
}

TEST(FormatNumber, NaNAndInfinitiesReadTheSameEverywhere) {
  const double inf = std::numeric_limits<double>::infinity();
  for (const int digits : {kShortest, 2, 6}) {
    EXPECT_EQ(format_number(std::nan(""), digits), "NaN");
    EXPECT_EQ(format_number(inf, digits), "inf");
    EXPECT_EQ(format_number(-inf, digits), "-inf");
  }
}

TEST(FormatLimit, OneTextPerKindOfLimit) {
  EXPECT_EQ(format_limit(-0.05, 0.05, std::nullopt), "|x| <= 0.05");
  EXPECT_EQ(format_limit(-1e-5, 1e-5, std::nullopt), "|x| <= 1e-05");
  EXPECT_EQ(format_limit(0.001, 0.002, std::nullopt), "[0.001, 0.002]");
  EXPECT_EQ(format_limit(std::nullopt, 0.1, std::nullopt), "<= 0.1");
  EXPECT_EQ(format_limit(0.999, std::nullopt, std::nullopt), ">= 0.999");
  EXPECT_EQ(format_limit(std::nullopt, std::nullopt, true), "= true");
  EXPECT_EQ(format_limit(std::nullopt, std::nullopt, false), "= false");
  EXPECT_EQ(format_limit(std::nullopt, std::nullopt, std::nullopt), "");
}

TEST(FormatLimit, BoundsAreShownExactly) {
  // A limit reads as it was written in the procedure, not rounded.
  EXPECT_EQ(format_limit(std::nullopt, 1.2345e-4, std::nullopt), "<= 0.00012345");
  EXPECT_EQ(format_limit(-2.5e-3, 2.0e-3, std::nullopt), "[-0.0025, 0.002]");
}

}  // namespace
}  // namespace hilt::report
