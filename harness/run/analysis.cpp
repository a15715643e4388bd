#include "harness/run/analysis.hpp"

#include <cmath>

#include "estimation/analysis.hpp"

namespace hilt::run {

procedures::MeasuredSet measurements_from(const estimation::AnalysisResult& result) {
  namespace m = procedures::measurement;
  procedures::MeasuredSet set;
  if (const auto& ge = result.gyro_encoder) {
    set.add(m::kDtGe, ge->delay_s, ge->stderr_s);
    set.add(m::kDtGeAbs, std::abs(ge->delay_s), ge->stderr_s);
    set.add(m::kHysteresis, ge->hysteresis_deg, ge->hysteresis_stderr_deg);
    set.add(m::kHysteresisAbs, std::abs(ge->hysteresis_deg), ge->hysteresis_stderr_deg);
    set.add_bool(m::kHysteresisSignificant, ge->hysteresis_significant);
    if (ge->r_squared) set.add(m::kRSquared, *ge->r_squared);
    if (ge->linearity_checked)
      set.add_bool(m::kLinear, ge->linear);
    else
      set.set_missing({m::kLinear}, "not checked (one inner rate only)");
    set.add(m::kRates, static_cast<double>(ge->rates.size()));
    for (const estimation::RateStair& r : ge->rates)
      set.add_data(procedures::stair_at_rate_name(r.rate_dps), r.stair_deg, "deg", r.stderr_deg);
  } else {
    set.set_missing({m::kDtGe, m::kDtGeAbs, m::kHysteresis, m::kHysteresisAbs,
                     m::kHysteresisSignificant, m::kRSquared, m::kLinear, m::kRates},
                    "gyro_encoder: " + result.gyro_encoder_reason);
  }
  if (const auto& ga = result.gyro_accel) {
    set.add(m::kDtGa, ga->delay_s, ga->stderr_s);
    set.add(m::kDtGaAbs, std::abs(ga->delay_s), ga->stderr_s);
    set.add(m::kFlips, static_cast<double>(ga->flips.size()));
    if (ga->consistency_checked)
      set.add_bool(m::kFlipsConsistent, ga->consistent);
    else
      set.set_missing({m::kFlipsConsistent}, "not checked (needs more than one pair of flips)");
  } else {
    set.set_missing({m::kDtGa, m::kDtGaAbs, m::kFlips, m::kFlipsConsistent},
                    "gyro_accel: " + result.gyro_accel_reason);
  }
  return set;
}

procedures::Analyser estimation_analyser(estimation::AnalysedCaptures* keep) {
  return [keep](const std::filesystem::path& capture) {
    if (!keep) return measurements_from(estimation::analyze_capture(capture));
    estimation::CaptureAnalysis analysis = estimation::analyze_capture_in_full(capture);
    procedures::MeasuredSet set = measurements_from(analysis.result);
    keep->keep(capture, std::move(analysis));
    return set;
  };
}

}  // namespace hilt::run
