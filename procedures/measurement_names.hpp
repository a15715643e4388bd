#pragma once
// The one table of measurement names: what the steps record, in which unit, and what each means.
// The engine (attitude, frame statistics, compensation) and the run's analyser (the estimates)
// record by these entries, the loader checks a procedure's limits against them, and
// docs/procedures.md lists them (a test keeps the list and the table the same).
#include <span>
#include <string>
#include <string_view>

namespace hilt::procedures {

struct MeasurementInfo {
  std::string_view name;
  std::string_view unit;  // "s", "deg", "%", "" (booleans and counts)
  bool is_bool = false;   // recorded as 1 or 0, limited by `expected: true|false`
  std::string_view meaning;
};

namespace measurement {
// Frame statistics of a capture phase (estimate and verify steps).
inline constexpr MeasurementInfo kNavFrames{"nav_frames", "", false,
                                            "valid NAV frames in the capture"};
inline constexpr MeasurementInfo kFrameLossPct{
    "frame_loss_pct", "%", false, "NAV frames missing from the counter sequence, percent"};
inline constexpr MeasurementInfo kCrcErrorPct{"crc_error_pct", "%", false,
                                              "CRC errors per candidate frame, percent"};
inline constexpr MeasurementInfo kCounterGaps{"counter_gaps", "", false,
                                              "places where the NAV counter jumps"};
// Gyro-encoder asynchrony (estimate and verify steps).
inline constexpr MeasurementInfo kDtGe{"dt_ge_s", "s", false,
                                       "gyro-encoder asynchrony (positive: the encoder leads)"};
inline constexpr MeasurementInfo kDtGeAbs{"dt_ge_abs_s", "s", false, "|dt_ge|"};
inline constexpr MeasurementInfo kHysteresis{
    "hysteresis_deg", "deg", false, "encoder hysteresis h, the intercept of the stair fit"};
inline constexpr MeasurementInfo kHysteresisAbs{"hysteresis_abs_deg", "deg", false, "|h|"};
inline constexpr MeasurementInfo kHysteresisSignificant{"hysteresis_significant", "", true,
                                                        "h differs from zero beyond its error"};
inline constexpr MeasurementInfo kRSquared{"r_squared", "", false,
                                           "R^2 of the stair-against-rate fit"};
inline constexpr MeasurementInfo kLinear{"linear", "", true,
                                         "the stairs agree with 2*w*dt_ge + h within their errors"};
inline constexpr MeasurementInfo kRates{"rates", "", false, "inner rates with a usable stair"};
// Gyro-accelerometer asynchrony (estimate and verify steps).
inline constexpr MeasurementInfo kDtGa{
    "dt_ga_s", "s", false, "gyro-accelerometer asynchrony (positive: the accelerometer lags)"};
inline constexpr MeasurementInfo kDtGaAbs{"dt_ga_abs_s", "s", false, "|dt_ga|"};
inline constexpr MeasurementInfo kFlips{"flips", "", false, "outer flips used"};
inline constexpr MeasurementInfo kFlipsConsistent{
    "flips_consistent", "", true, "the flips agree with the model within their errors"};
// The attitude step.
inline constexpr MeasurementInfo kHeadingError{"heading_error_deg", "deg", false,
                                               "unit heading minus requested (attitude step)"};
inline constexpr MeasurementInfo kPitchError{"pitch_error_deg", "deg", false,
                                             "unit pitch minus requested (attitude step)"};
inline constexpr MeasurementInfo kRollError{"roll_error_deg", "deg", false,
                                            "unit roll minus requested (attitude step)"};
// A precision-targeted scheme step (its targets are its limits, set by target_stderr).
inline constexpr MeasurementInfo kBlocks{
    "blocks", "", false, "blocks of one cycle at every rate the targeted scheme ran"};
inline constexpr MeasurementInfo kDtGeStderr{"dt_ge_stderr_s", "s", false,
                                             "standard error of dt_ge reached (targeted scheme)"};
inline constexpr MeasurementInfo kDtGaStderr{"dt_ga_stderr_s", "s", false,
                                             "standard error of dt_ga reached (targeted scheme)"};
inline constexpr MeasurementInfo kHysteresisStderr{"hysteresis_stderr_deg", "deg", false,
                                                   "standard error of h reached (targeted scheme)"};
// The compensate step's data (no limits: what was sent to the unit).
inline constexpr MeasurementInfo kEncoderDelay{"encoder_delay_s", "s", false,
                                               "encoder delay sent with SET_COMPENSATION"};
inline constexpr MeasurementInfo kAccelDelay{"accel_delay_s", "s", false,
                                             "accelerometer delay sent with SET_COMPENSATION"};
}  // namespace measurement

// The names a procedure's limits may refer to (every entry above but the targeted scheme's and the
// compensate step's), in the order of docs/procedures.md.
std::span<const MeasurementInfo> limitable_measurements() noexcept;
const MeasurementInfo* find_limitable_measurement(std::string_view name) noexcept;

// The per-rate stair recorded as data beside kRates: "stair_deg_at_<R>_dps", R the nominal rate
// in 3 significant digits (5.99957 -> 6), unit deg.
std::string stair_at_rate_name(double rate_dps);

// What a targeted scheme records for a target on `estimate` (kDtGe -> kDtGeStderr, ...); nullptr
// for a measurement that cannot be a target.
const MeasurementInfo* stderr_measurement(std::string_view estimate) noexcept;

}  // namespace hilt::procedures
