#include "procedures/scheme_timing.hpp"

#include <cmath>

namespace hilt::procedures {

namespace {
// A move through `angle` at `rate` with trapezoidal acceleration `accel` from rest to rest (or a
// triangle when the angle is too short to reach the rate).
double move_s(double angle_deg, double rate_dps, double accel_dps2) noexcept {
  const double ramp_deg = rate_dps * rate_dps / accel_dps2;  // both ramps together
  if (angle_deg <= ramp_deg) return 2.0 * std::sqrt(angle_deg / accel_dps2);
  return angle_deg / rate_dps + rate_dps / accel_dps2;
}
}  // namespace

double scheme_duration_s(double inner_rate_dps, int cycles, double outer_rate_dps,
                         double outer_angle_deg) noexcept {
  const double inner = move_s(360.0, inner_rate_dps, kInnerAccelDps2);
  const double outer = move_s(outer_angle_deg, outer_rate_dps, kOuterAccelDps2);
  return 2.0 * (2.0 * cycles * inner) + 2.0 * outer;  // steps 1 and 3; steps 2 and 4
}

namespace {
double rounds_s(const SchemeParams& s, int cycles) noexcept {
  double total = 0;
  for (double rate : s.inner_rates_dps)
    total += s.rest_s + scheme_duration_s(rate, cycles, s.outer_rate_dps, s.outer_angle_deg);
  return total;
}
}  // namespace

double scheme_step_duration_s(const SchemeParams& s) noexcept {
  return s.targeted() ? targeted_scheme_duration_s(s, s.max_cycles) : rounds_s(s, s.cycles);
}

double targeted_scheme_duration_s(const SchemeParams& s, int blocks) noexcept {
  return blocks * rounds_s(s, 1) + s.rest_s;
}

double step_duration_s(const Step& step) noexcept {
  if (const auto* s = std::get_if<SchemeStep>(&step.params))
    return scheme_step_duration_s(s->scheme);
  if (const auto* v = std::get_if<VerifyStep>(&step.params))
    return scheme_step_duration_s(v->scheme);
  if (const auto* w = std::get_if<WaitStep>(&step.params)) return w->duration_s;
  if (const auto* a = std::get_if<AttitudeStep>(&step.params)) return a->settle_s + 1.0;
  if (const auto* n = std::get_if<NavResetStep>(&step.params)) return n->settle_s;
  return 0;
}

}  // namespace hilt::procedures
