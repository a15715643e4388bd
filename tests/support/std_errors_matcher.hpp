#pragma once
// A gmock matcher for estimates that carry a standard error: the estimate is within k standard
// errors of the truth. Like Ceres' IsNearQuaternion it explains a failure, here in standard
// errors, so a failing accuracy test says how far off it was and not only that it was:
//
//   EXPECT_THAT(r.delay_s, IsWithinStdErrors(truth_s, r.stderr_s, 3));
//   Expected: is within 3 standard errors (1e-07) of 0.00035
//     Actual: 0.00035045 (4.5e-07 from it: 4.5 standard errors)
#include <gmock/gmock.h>

#include <cmath>
#include <ostream>

namespace hilt::testing {

class WithinStdErrorsMatcher {
 public:
  using is_gtest_matcher = void;

  WithinStdErrorsMatcher(double truth, double std_error, double k, double floor)
      : truth_(truth), std_error_(std_error), k_(k), floor_(floor) {}

  bool MatchAndExplain(double estimate, std::ostream* os) const {
    const bool valid_std_error = std::isfinite(std_error_) && std_error_ >= 0;
    const double error = estimate - truth_;
    if (os != nullptr) {
      *os << error << " from it: " << error / std_error_ << " standard errors";
      if (!valid_std_error) *os << " (not a valid standard error)";
    }
    return valid_std_error && std::isfinite(estimate) &&
           std::abs(error) <= k_ * std_error_ + floor_;
  }
  void DescribeTo(std::ostream* os) const {
    *os << "is within " << k_ << " standard errors (" << std_error_ << ")";
    if (floor_ > 0) *os << " + " << floor_;
    *os << " of " << truth_;
  }
  void DescribeNegationTo(std::ostream* os) const {
    *os << "is not within " << k_ << " standard errors (" << std_error_ << ")";
    if (floor_ > 0) *os << " + " << floor_;
    *os << " of " << truth_;
  }

 private:
  double truth_, std_error_, k_, floor_;
};

// |estimate - truth| <= k * std_error + floor. `floor` covers what the standard error does not
// model (e.g. float rounding of the wire format); 0 when the standard error is the whole story.
inline WithinStdErrorsMatcher IsWithinStdErrors(double truth, double std_error, double k,
                                                double floor = 0) {
  return WithinStdErrorsMatcher(truth, std_error, k, floor);
}

}  // namespace hilt::testing
