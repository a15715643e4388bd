#pragma once
// Gyro-accelerometer asynchrony: per outer flip, the velocity step along the horizontal direction
// perpendicular to the outer axis from fits before and after the flip (Schuler drift as a
// quadratic, the inner-rotation modulation of the accelerometer biases as integrals of cos/sin of
// the inner angle, random-walk noise on increments); then dt_ga jointly with the accelerometer-bias
// term across the flips. See docs/estimation.md for the sign derivation.
#include <optional>
#include <string>

#include "estimation/result.hpp"
#include "estimation/segmentation.hpp"

namespace hilt::estimation {

struct GyroAccelOptions {
  double fit_window_s = 120.0;  // velocity fitted over at most this long each side of a flip
  double min_window_s = 5.0;    // less data than this on a side: the flip is not used
  double margin_s = 0.1;        // rest kept out of the fits each side of the outer motion
  double min_angle_deg = 10.0;  // smaller outer moves are not flips
  double min_p_value = 1e-3;    // consistent when the chi^2 p-value is above
  double plot_span_s = 10.0;    // length of the plotted fit lines each side of a flip
  // > 0: the velocity random walk ((m/s)/sqrt(s)) is taken as given instead of the side fits'
  // chi^2 per degree of freedom (the precision plan, estimation/precision_plan.hpp).
  double assumed_vrw_mps_per_rts = 0.0;
  std::string validate() const;
};

std::optional<GyroAccelResult> estimate_gyro_accel(const CaptureSeries& series,
                                                   const Segmentation& segmentation,
                                                   const GyroAccelOptions& options,
                                                   std::string& reason);

// The joint part alone: dt_ga (and the bias terms when separable) from result.flips' steps, gains
// and bias coefficients; sets the verdict and the flips' residuals.
void fit_flips(GyroAccelResult& result, const GyroAccelOptions& options);

}  // namespace hilt::estimation
