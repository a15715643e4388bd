#include "harness/run/analysis.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "estimation/analysis.hpp"

namespace hilt::harness::run {

procedures::MeasuredSet measurements_from(const estimation::AnalysisResult& result) {
  procedures::MeasuredSet set;
  if (const auto& ge = result.gyro_encoder) {
    set.add("dt_ge_s", ge->delay_s, "s", ge->stderr_s);
    set.add("dt_ge_abs_s", std::abs(ge->delay_s), "s", ge->stderr_s);
    set.add("hysteresis_deg", ge->hysteresis_deg, "deg", ge->hysteresis_stderr_deg);
    set.add("hysteresis_abs_deg", std::abs(ge->hysteresis_deg), "deg", ge->hysteresis_stderr_deg);
    set.add_bool("hysteresis_significant", ge->hysteresis_significant);
    if (ge->r_squared) set.add("r_squared", *ge->r_squared, "");
    if (ge->linearity_checked)
      set.add_bool("linear", ge->linear);
    else
      set.set_missing({"linear"}, "not checked (one inner rate only)");
    set.add("rates", static_cast<double>(ge->rates.size()), "");
    for (const estimation::RateStair& r : ge->rates) {
      std::ostringstream name;  // the nominal rate: 3 significant digits (5.99957 -> 6)
      name << std::setprecision(3) << "stair_deg_at_" << r.rate_dps << "_dps";
      set.add(name.str(), r.stair_deg, "deg", r.stderr_deg);
    }
  } else {
    set.set_missing({"dt_ge_s", "dt_ge_abs_s", "hysteresis_deg", "hysteresis_abs_deg",
                     "hysteresis_significant", "r_squared", "linear", "rates"},
                    "gyro_encoder: " + result.gyro_encoder_reason);
  }
  if (const auto& ga = result.gyro_accel) {
    set.add("dt_ga_s", ga->delay_s, "s", ga->stderr_s);
    set.add("dt_ga_abs_s", std::abs(ga->delay_s), "s", ga->stderr_s);
    set.add("flips", static_cast<double>(ga->flips.size()), "");
    if (ga->consistency_checked)
      set.add_bool("flips_consistent", ga->consistent);
    else
      set.set_missing({"flips_consistent"}, "not checked (needs more than one pair of flips)");
  } else {
    set.set_missing({"dt_ga_s", "dt_ga_abs_s", "flips", "flips_consistent"},
                    "gyro_accel: " + result.gyro_accel_reason);
  }
  return set;
}

procedures::Analyser estimation_analyser() {
  return [](const std::filesystem::path& capture) {
    return measurements_from(estimation::analyze_capture(capture));
  };
}

}  // namespace hilt::harness::run
