#include "sim/axis_profile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace hilt::sim {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

void require_positive(double value, const char* what) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw InputError(std::string("axis profile: ") + what + " must be positive and finite, got " +
                     std::to_string(value));
  }
}
}  // namespace

AxisProfile::AxisProfile(double angle_deg) { segments_.push_back({-kInf, angle_deg, 0.0, 0.0}); }

std::size_t AxisProfile::search(double t_s) const noexcept {
  // Last segment with t_start_s <= t_s (the first one starts at -inf).
  auto it = std::upper_bound(segments_.begin(), segments_.end(), t_s,
                             [](double t, const ProfileSegment& s) { return t < s.t_start_s; });
  hint_ = static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, (it - segments_.begin()) - 1));
  return hint_;
}

void AxisProfile::truncate_at(double t_s) {
  const std::size_t i = index_at(t_s);
  const ProfileSample now = at(t_s);
  segments_.resize(i + 1);
  if (segments_[i].t_start_s == t_s) segments_.pop_back();
  segments_.push_back({t_s, now.angle_deg, now.rate_dps, 0.0});
}

double AxisProfile::append_trapezoid(double t_s, double angle_deg, double delta_deg,
                                     double max_rate_dps, double accel_dps2) {
  // Called with a rest segment at t_s as the last one; replaces it by the move.
  segments_.pop_back();
  const double dir = delta_deg >= 0 ? 1.0 : -1.0;
  const double distance = std::abs(delta_deg);
  if (distance == 0.0) {
    segments_.push_back({t_s, angle_deg, 0.0, 0.0});
    return t_s;
  }
  double accel_time, cruise_time, peak;
  if (distance >= max_rate_dps * max_rate_dps / accel_dps2) {
    peak = max_rate_dps;
    accel_time = max_rate_dps / accel_dps2;
    cruise_time = distance / max_rate_dps - accel_time;
  } else {  // triangular: never reaches the maximum rate
    accel_time = std::sqrt(distance / accel_dps2);
    peak = accel_dps2 * accel_time;
    cruise_time = 0.0;
  }
  const double ramp_deg = 0.5 * accel_dps2 * accel_time * accel_time;
  segments_.push_back({t_s, angle_deg, 0.0, dir * accel_dps2});
  if (cruise_time > 0.0) {
    segments_.push_back({t_s + accel_time, angle_deg + dir * ramp_deg, dir * peak, 0.0});
  }
  const double t_decel = t_s + accel_time + cruise_time;
  segments_.push_back(
      {t_decel, angle_deg + delta_deg - dir * ramp_deg, dir * peak, -dir * accel_dps2});
  const double t_end = t_decel + accel_time;
  // The hold takes the exact target so that long schemes do not accumulate rounding.
  segments_.push_back({t_end, angle_deg + delta_deg, 0.0, 0.0});
  return t_end;
}

void AxisProfile::stop(double t_s, double accel_dps2) {
  require_positive(accel_dps2, "stop acceleration");
  truncate_at(t_s);
  const ProfileSegment now = segments_.back();
  if (now.rate_dps == 0.0) return;
  const double dir = now.rate_dps > 0 ? 1.0 : -1.0;
  const double stop_time = std::abs(now.rate_dps) / accel_dps2;
  segments_.back().accel_dps2 = -dir * accel_dps2;
  const double angle_end = now.angle_deg + 0.5 * now.rate_dps * stop_time;
  segments_.push_back({t_s + stop_time, angle_end, 0.0, 0.0});
}

void AxisProfile::move_by(double t_s, double delta_deg, double max_rate_dps, double accel_dps2) {
  require_positive(max_rate_dps, "maximum rate");
  require_positive(accel_dps2, "acceleration");
  if (!std::isfinite(delta_deg)) throw InputError("axis profile: move distance is not finite");
  const double start_angle = at(t_s).angle_deg;
  stop(t_s, accel_dps2);
  const ProfileSegment rest = segments_.back();
  append_trapezoid(rest.t_start_s, rest.angle_deg, start_angle + delta_deg - rest.angle_deg,
                   max_rate_dps, accel_dps2);
}

void AxisProfile::set_rate(double t_s, double rate_dps, double accel_dps2) {
  require_positive(accel_dps2, "acceleration");
  if (!std::isfinite(rate_dps)) throw InputError("axis profile: rate is not finite");
  truncate_at(t_s);
  const ProfileSegment now = segments_.back();
  const double change = rate_dps - now.rate_dps;
  if (change == 0.0) return;
  const double ramp_time = std::abs(change) / accel_dps2;
  segments_.back().accel_dps2 = change > 0 ? accel_dps2 : -accel_dps2;
  const double angle_end = now.angle_deg + 0.5 * (now.rate_dps + rate_dps) * ramp_time;
  segments_.push_back({t_s + ramp_time, angle_end, rate_dps, 0.0});
}

double AxisProfile::append_move(double delta_deg, double max_rate_dps, double accel_dps2) {
  require_positive(max_rate_dps, "maximum rate");
  require_positive(accel_dps2, "acceleration");
  const ProfileSegment last = segments_.back();
  if (last.rate_dps != 0.0 || last.accel_dps2 != 0.0) {
    throw Error("axis profile: append_move needs a plan that ends at rest");
  }
  if (last.t_start_s == -kInf) throw Error("axis profile: append_move needs a start time");
  return append_trapezoid(last.t_start_s, last.angle_deg, delta_deg, max_rate_dps, accel_dps2);
}

double AxisProfile::end_of_motion_s() const noexcept {
  const ProfileSegment& last = segments_.back();
  if (last.rate_dps != 0.0) return kInf;
  // Walk back over trailing rest segments.
  for (std::size_t i = segments_.size(); i-- > 0;) {
    const ProfileSegment& s = segments_[i];
    if (s.rate_dps != 0.0 || s.accel_dps2 != 0.0) {
      return i + 1 < segments_.size() ? segments_[i + 1].t_start_s : kInf;
    }
  }
  return -kInf;
}

bool AxisProfile::at_rest_across(double t0_s, double t1_s) const noexcept {
  const std::size_t i0 = index_at(t0_s);
  const std::size_t i1 = index_at(t1_s);
  for (std::size_t i = i0; i <= i1; ++i) {
    if (!at_rest(segments_[i])) return false;
  }
  return true;
}

void AxisProfile::forget_before(double t_s) {
  const std::size_t i = index_at(t_s);
  if (i > 0) segments_.erase(segments_.begin(), segments_.begin() + static_cast<std::ptrdiff_t>(i));
}

}  // namespace hilt::sim
