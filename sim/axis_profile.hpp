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

  ProfileSample at(double t_s) const noexcept { return sample(segments_[index_at(t_s)], t_s); }

  // The segment holding t_s and the time it ends (the next one's start; +infinity for the last):
  // the simulator looks a segment up once per integration piece and samples it at every node.
  struct Span {
    const ProfileSegment* segment;
    double end_s;
  };
  Span span_at(double t_s) const noexcept {
    const std::size_t i = index_at(t_s);
    return {&segments_[i], i + 1 < segments_.size() ? segments_[i + 1].t_start_s
                                                    : std::numeric_limits<double>::infinity()};
  }
  // The segment's motion at t_s (at() for the segment that holds t_s).
  static ProfileSample sample(const ProfileSegment& s, double t_s) noexcept {
    if (s.t_start_s == -std::numeric_limits<double>::infinity())
      return {s.angle_deg, s.rate_dps, s.accel_dps2};
    const double dt = t_s - s.t_start_s;
    return {s.angle_deg + dt * (s.rate_dps + 0.5 * s.accel_dps2 * dt),
            s.rate_dps + s.accel_dps2 * dt, s.accel_dps2};
  }
  static bool at_rest(const ProfileSegment& s) noexcept {
    return s.rate_dps == 0.0 && s.accel_dps2 == 0.0;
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
  double next_breakpoint_after(double t_s) const noexcept { return span_at(t_s).end_s; }
  // True when rate and acceleration are zero over all of [t0_s, t1_s] (t0_s <= t1_s).
  bool at_rest_during(double t0_s, double t1_s) const noexcept {
    return at_rest_during(span_at(t0_s), t0_s, t1_s);
  }
  // The same from the span at t0_s: one lookup when [t0_s, t1_s] lies in one segment.
  bool at_rest_during(const Span& at_t0, double t0_s, double t1_s) const noexcept {
    return t1_s < at_t0.end_s ? at_rest(*at_t0.segment) : at_rest_across(t0_s, t1_s);
  }
  // Drops segments that ended before t_s (bounded memory in long runs).
  void forget_before(double t_s);

  const std::vector<ProfileSegment>& segments() const noexcept { return segments_; }

 private:
  // The segment holding t_s: the hint's or the next one, else a binary search.
  std::size_t index_at(double t_s) const noexcept {
    const std::size_t n = segments_.size(), h = hint_;
    if (h < n && segments_[h].t_start_s <= t_s) {
      if (h + 1 == n || t_s < segments_[h + 1].t_start_s) return h;
      if (h + 2 == n || t_s < segments_[h + 2].t_start_s) return hint_ = h + 1;
    }
    return search(t_s);
  }
  std::size_t search(double t_s) const noexcept;
  bool at_rest_across(double t0_s, double t1_s) const noexcept;  // over several segments
  void truncate_at(double t_s);  // the plan after t_s is dropped; a segment starts at t_s
  double append_trapezoid(double t_s, double angle_deg, double delta_deg, double max_rate_dps,
                          double accel_dps2);

  std::vector<ProfileSegment> segments_;  // sorted by t_start_s; the last one has zero accel
  // Index of the last lookup: samples come mostly in time order, so the next one is usually in
  // the same or the next segment. (A cache only; the owner serialises access.)
  mutable std::size_t hint_ = 0;
};

}  // namespace hilt::sim
