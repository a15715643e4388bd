#pragma once
// Gyro-encoder asynchrony: heading steps at the inner transitions from a joint least-squares model
// of each inner run on frame-to-frame heading increments (random walk + white encoder quantisation,
// whitened exactly), then the weighted fit stair = 2 w dt_ge + h across rates. See
// docs/estimation.md for the model, the cos(phi_out) projection and the hysteresis normalisation.
#include <optional>
#include <string>

#include "estimation/rate_linearity.hpp"
#include "estimation/result.hpp"
#include "estimation/segmentation.hpp"

namespace hilt::estimation {

struct GyroEncoderOptions {
  int harmonics = 2;                     // harmonics of the inner encoder angle in the model
  double min_abs_cos_outer = 0.3;        // events with the inner axis nearly horizontal are skipped
  double rate_cluster_tolerance = 0.02;  // relative: events within this share one rate
  double significance_sigma = 3.0;       // hysteresis significant beyond this many stderr
  double min_p_value = 1e-3;             // linear / consistent when the chi^2 p-value is above
  double plot_span_s = 2.0;              // length of the plotted fit lines each side of an event
  // 0: one joint model per inner run (all its transitions); > 0: one local model per transition
  // reaching this far beyond its ramp (faster, but the harmonics are less well separated).
  double fit_window_s = 0.0;
  // > 0: the heading random walk (deg/sqrt(h)) is taken as given instead of estimated from the
  // residuals, the level noise is the encoder quantisation, and the covariances are not scaled by
  // the residuals' chi^2 per degree of freedom. On a noise-free capture of a scheme's geometry the
  // standard errors are then those the estimator reports for data of that noise (the precision
  // plan, estimation/precision_plan.hpp).
  double assumed_arw_dpsh = 0.0;
  std::string validate() const;
};

// Fits every inner run; fills events, runs and notes. Empty (with `reason`) when no usable event.
std::optional<GyroEncoderResult> estimate_gyro_encoder(const CaptureSeries& series,
                                                       const Segmentation& segmentation,
                                                       const GyroEncoderOptions& options,
                                                       std::string& reason);

// The cross-rate part alone, fit_across_rates, is the rate-linearity model (rate_linearity.hpp).

}  // namespace hilt::estimation
