#pragma once
// The rate-linearity model of the gyro-encoder asynchrony: every usable inner event's normalised
// stair against its rate, stair_i = 2 w_i dt_ge + c_i h (c_i = 1 for turn-rounds, the event's
// hysteresis coefficient for starts and stops), fitted by weighted least squares with weights
// 1 / stderr_i^2; then per rate the weighted mean stairs and the chi^2 of the groups (rate, c)
// about the line, which decides `linear`. See docs/estimation.md, "Fit across rates".
#include "estimation/result.hpp"

namespace hilt::estimation {

struct GyroEncoderOptions;  // estimation/gyro_encoder.hpp: rate_cluster_tolerance,
                            // significance_sigma and min_p_value apply here

// Groups result.events by rate, fits the line and sets delay_s, stderr_s, the hysteresis, the
// events' normalized_residual, rates, chi2, dof, p_value, linearity_checked, linear and
// r_squared. Events without a finite positive stderr or rate are left out; none left: unchanged.
void fit_across_rates(GyroEncoderResult& result, const GyroEncoderOptions& options);

}  // namespace hilt::estimation
