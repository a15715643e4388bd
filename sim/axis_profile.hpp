#pragma once
// One rotary axis as a piecewise-constant-acceleration profile: angle, rate and acceleration are
// exact (analytic) at any time, past or future, so sensors can be sampled at shifted times
// (t + dt_ge, t - dt_ga) without interpolation. Angles are unwrapped (continuous) degrees.
#include <algorithm>
#include <cstddef>
#include <limits>
#include <vector>

namespace hilt::sim {

struct ProfileSegment {
  double t_start_s;   // the segment holds from here to the next segment's start
  double angle_deg;   // at t_start_s, unwrapped
  double rate_dps;    // at t_start_s
  double accel_dps2;  // constant within the segment
};

struct ProfileSample {
  double angle_deg;  // unwrapped
  double rate_dps;
  double accel_dps2;
};

class AxisProfile {
 public:
  explicit AxisProfile(double angle_deg = 0.0);

  // Inline: the simulator asks about 30 times per 5 ms cycle.
  ProfileSample at(double t_s) const noexcept {
    const ProfileSegment& s = segments_[index_at(t_s)];
    if (s.t_start_s == -std::numeric_limits<double>::infinity())
      return {s.angle_deg, s.rate_dps, s.accel_dps2};
    const double dt = t_s - s.t_start_s;
    return {s.angle_deg + dt * (s.rate_dps + 0.5 * s.accel_dps2 * dt),
            s.rate_dps + s.accel_dps2 * dt, s.accel_dps2};
  }

  // Commands replace the plan from t_s on (the past is kept for samples at earlier times).
  // Trapezoidal move by delta_deg (signed) that ends at rest; if the axis is moving at t_s it
  // first decelerates to rest at accel_dps2, then moves the remaining way.
  void move_by(double t_s, double delta_deg, double max_rate_dps, double accel_dps2);
  // Ramps the rate to rate_dps at accel_dps2, then holds that rate.
  void set_rate(double t_s, double rate_dps, double accel_dps2);
  // Decelerates to rest at accel_dps2 and holds.
  void stop(double t_s, double accel_dps2);
  // Appends a trapezoidal move from rest after the end of the current plan (which must end at
  // rest); returns the time the move ends. Used to plan a whole rotation scheme at once.
  double append_move(double delta_deg, double max_rate_dps, double accel_dps2);

  // Time from which the axis is at rest for good; +infinity in rate mode.
  double end_of_motion_s() const noexcept;
  // Start of the first segment strictly after t_s; +infinity if none.
  double next_breakpoint_after(double t_s) const noexcept;
  // True when rate and acceleration are zero over all of [t0_s, t1_s].
  bool at_rest_during(double t0_s, double t1_s) const noexcept;
  // Drops segments that ended before t_s (bounded memory in long runs).
  void forget_before(double t_s);

  const std::vector<ProfileSegment>& segments() const noexcept { return segments_; }

 private:
  // The segment holding t_s: the hint's or the next one, else a binary search.
  std::size_t index_at(double t_s) const noexcept {
    const std::size_t n = segments_.size();
    for (std::size_t h = hint_ < n ? hint_ : 0, end = std::min(n, h + 2); h < end; ++h) {
      if (segments_[h].t_start_s <= t_s && (h + 1 == n || t_s < segments_[h + 1].t_start_s)) {
        hint_ = h;
        return h;
      }
    }
    return search(t_s);
  }
  std::size_t search(double t_s) const noexcept;
  void truncate_at(double t_s);  // the plan after t_s is dropped; a segment starts at t_s
  double append_trapezoid(double t_s, double angle_deg, double delta_deg, double max_rate_dps,
                          double accel_dps2);

  std::vector<ProfileSegment> segments_;  // sorted by t_start_s; the last one has zero accel
  // Index of the last lookup: samples come mostly in time order, so the next one is usually in
  // the same or the next segment. (A cache only; the owner serialises access.)
  mutable std::size_t hint_ = 0;
};

}  // namespace hilt::sim
