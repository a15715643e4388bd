#pragma once
// Precision planning (`hilt plan`, precision-targeted schemes): the standard errors the estimators
// will report for a scheme, before it runs. The estimators themselves run on the scheme's
// noise-free geometry (scheme_geometry.hpp) with the unit's noise given instead of estimated
// (GyroEncoderOptions::assumed_arw_dpsh, GyroAccelOptions::assumed_vrw_mps_per_rts), so every
// standard error comes from the estimators' own design matrices and weights: the segmentation, the
// per-run heading models (ramps, nuisances, hysteresis switches, quantisation), the per-flip
// velocity models, the cross-rate fit and the fit across the flips. See docs/estimation.md.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "estimation/analysis.hpp"
#include "estimation/scheme_geometry.hpp"

namespace hilt::estimation {

// The unit's random walks: what the estimators' noise models carry.
struct UnitNoise {
  double gyro_arw_dpsh = 0.0005;  // angle random walk (the heading's), deg/sqrt(h)
  double accel_vrw_ug_rhz = 5.0;  // velocity random walk, ug/sqrt(Hz) (1 ug = 9.80665e-6 m/s^2)
  // Empty when valid, otherwise "<field> ...".
  std::string validate() const;
};

// The noise a capture shows (`hilt plan --noise-from`): the medians of the estimators' per-run
// heading random walks and per-flip velocity random walks. A block the analysis could not produce
// keeps `fallback`'s value and adds a note.
UnitNoise noise_from_analysis(const AnalysisResult& result, const UnitNoise& fallback,
                              std::vector<std::string>& notes);

struct PrecisionPrediction {
  int blocks = 1;
  double rig_time_s = 0;                        // of the geometry
  std::optional<double> dt_ge_stderr_s;         // none: no usable inner event
  std::optional<double> hysteresis_stderr_deg;  // none: h not separable
  // The smallest change of the apparent delay from the lowest to the highest rate (a stair that
  // does not grow in proportion to the rate) that fails `linear` with `kDetectionPower`
  // probability; none: the linearity is not checked (one rate).
  std::optional<double> min_nonlinearity_s;
  std::optional<double> dt_ga_stderr_s;  // none: no usable flip
  int inner_events = 0, flips = 0;
  std::string gyro_encoder_reason, gyro_accel_reason;  // why a block is absent
};

inline constexpr double kDetectionPower = 0.9;

// The prediction for a capture phase (its schemes in order), or one scheme. Throws
// hilt::InputError for an invalid geometry, noise or options.
PrecisionPrediction predict_precision(std::span<const SchemeGeometry> phase, const UnitNoise& noise,
                                      const AnalysisOptions& options = {});
PrecisionPrediction predict_precision(const SchemeGeometry& geometry, const UnitNoise& noise,
                                      const AnalysisOptions& options = {});

// The predictions after 1, 2, ..., max_blocks blocks of `geometry` (its `blocks` is ignored). The
// heading and velocity fits never reach across a block's outer flips, so the events of a middle
// block repeat exactly: two analyses (one block; three blocks) give every count through the
// estimators' own cross-rate and flip fits.
std::vector<PrecisionPrediction> predict_blocks(const SchemeGeometry& geometry, int max_blocks,
                                                const UnitNoise& noise,
                                                const AnalysisOptions& options = {});

// The smallest apparent-delay change across the rates of `result` (the events' standard errors as
// they are) that the linearity check detects with probability `power`; none when not checked.
std::optional<double> min_detectable_nonlinearity_s(const GyroEncoderResult& result,
                                                    const GyroEncoderOptions& options,
                                                    double power = kDetectionPower);

}  // namespace hilt::estimation
