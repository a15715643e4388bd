#include "estimation/scheme_geometry.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "rins_io/messages.hpp"

namespace hilt::estimation {
namespace {

// A move from rest to rest through `distance_deg` (signed): accelerate, cruise, decelerate, or a
// triangle when too short to reach the rate.
struct Move {
  double t0_s = 0;
  double from_deg = 0, distance_deg = 0;
  double rate_dps = 0, accel_dps2 = 0;

  double duration_s() const noexcept {
    const double d = std::abs(distance_deg);
    if (d >= rate_dps * rate_dps / accel_dps2) return d / rate_dps + rate_dps / accel_dps2;
    return 2.0 * std::sqrt(d / accel_dps2);
  }
  double end_s() const noexcept { return t0_s + duration_s(); }
  double to_deg() const noexcept { return from_deg + distance_deg; }

  double angle_at(double t_s) const noexcept {
    const double d = std::abs(distance_deg), sign = distance_deg < 0 ? -1.0 : 1.0;
    const double total = duration_s();
    const double tau = std::clamp(t_s - t0_s, 0.0, total);
    const double peak = std::min(rate_dps, std::sqrt(d * accel_dps2));
    const double t_acc = peak / accel_dps2;
    double travelled = 0;
    if (tau < t_acc)
      travelled = 0.5 * accel_dps2 * tau * tau;
    else if (tau < total - t_acc)
      travelled = 0.5 * peak * t_acc + peak * (tau - t_acc);
    else
      travelled = d - 0.5 * accel_dps2 * (total - tau) * (total - tau);
    return from_deg + sign * travelled;
  }
};

// The moves of one axis in time order; angle() is asked at increasing times.
class AxisTimeline {
 public:
  void add(double t0_s, double distance_deg, double rate_dps, double accel_dps2) {
    moves_.push_back({t0_s, end_deg_, distance_deg, rate_dps, accel_dps2});
    end_deg_ += distance_deg;
  }
  double angle(double t_s) {
    while (next_ < moves_.size() && moves_[next_].end_s() <= t_s)
      rest_deg_ = moves_[next_++].to_deg();
    if (next_ < moves_.size() && moves_[next_].t0_s < t_s) return moves_[next_].angle_at(t_s);
    return rest_deg_;
  }

 private:
  std::vector<Move> moves_;
  std::size_t next_ = 0;
  double end_deg_ = 0, rest_deg_ = 0;
};

std::uint32_t encoder_counts(double angle_deg) {
  const std::int64_t per_rev = rins_io::kEncoderCountsPerRev;
  const std::int64_t counts = std::llround(angle_deg / 360.0 * static_cast<double>(per_rev));
  return static_cast<std::uint32_t>(((counts % per_rev) + per_rev) % per_rev);
}

double move_s(double distance_deg, double rate_dps, double accel_dps2) {
  return Move{0, 0, distance_deg, rate_dps, accel_dps2}.duration_s();
}

}  // namespace

std::string SchemeGeometry::validate() const {
  if (inner_rates_dps.empty()) return "inner_rates_dps is empty";
  for (double r : inner_rates_dps)
    if (!(r >= rins_io::kMinInnerRateDps && r <= rins_io::kMaxInnerRateDps))
      return fmt::format("inner rate {} deg/s is outside {} .. {}", r, rins_io::kMinInnerRateDps,
                         rins_io::kMaxInnerRateDps);
  if (cycles < 1 || cycles > rins_io::kMaxInnerCycles) return "cycles must be in 1 .. 100";
  if (blocks < 1) return "blocks must be >= 1";
  if (!(outer_rate_dps >= rins_io::kMinOuterRateDps && outer_rate_dps <= rins_io::kMaxOuterRateDps))
    return "outer_rate_dps is outside the ICD's range";
  if (!(outer_angle_deg >= rins_io::kMinOuterAngleDeg &&
        outer_angle_deg <= rins_io::kMaxOuterAngleDeg))
    return "outer_angle_deg is outside the ICD's range";
  if (!(rest_s >= 0) || !(tail_s >= 0)) return "rest_s and tail_s must be >= 0";
  if (!(inner_accel_dps2 > 0) || !(outer_accel_dps2 > 0)) return "accelerations must be > 0";
  return {};
}

double SchemeGeometry::block_duration_s() const {
  double t = 0;
  for (double rate : inner_rates_dps)
    t += rest_s + 4.0 * cycles * move_s(360.0, rate, inner_accel_dps2) +
         2.0 * move_s(outer_angle_deg, outer_rate_dps, outer_accel_dps2);
  return t;
}

double SchemeGeometry::duration_s() const { return blocks * block_duration_s() + tail_s; }

GeometrySeries geometry_series(std::span<const SchemeGeometry> phase) {
  if (phase.empty()) throw InputError("scheme geometry: no scheme");
  for (const SchemeGeometry& g : phase)
    if (const std::string bad = g.validate(); !bad.empty())
      throw InputError("scheme geometry: " + bad);
  GeometrySeries out;
  AxisTimeline inner, outer;
  double t = 0;
  for (const SchemeGeometry& g : phase) {
    auto inner_step = [&](double rate) {
      for (int c = 0; c < g.cycles; ++c) {
        inner.add(t, +360.0, rate, g.inner_accel_dps2);
        t += move_s(360.0, rate, g.inner_accel_dps2);
        inner.add(t, -360.0, rate, g.inner_accel_dps2);
        t += move_s(360.0, rate, g.inner_accel_dps2);
      }
    };
    auto outer_step = [&](double angle) {
      outer.add(t, angle, g.outer_rate_dps, g.outer_accel_dps2);
      t += move_s(angle, g.outer_rate_dps, g.outer_accel_dps2);
    };
    for (int b = 0; b < g.blocks; ++b) {
      out.block_start_s.push_back(t);
      for (double rate : g.inner_rates_dps) {
        t += g.rest_s;
        inner_step(rate);
        outer_step(+g.outer_angle_deg);
        inner_step(rate);
        outer_step(-g.outer_angle_deg);
      }
    }
    t += g.tail_s;
  }
  const SchemeGeometry& g = phase.front();
  const double end_s = t;
  const auto frames = static_cast<std::int64_t>(std::floor(end_s * rins_io::kNavRateHz)) + 1;
  SeriesBuilder builder;
  builder.reserve(static_cast<std::size_t>(frames));
  rins_io::NavSample s;
  s.status = rins_io::kStatusNavValid;
  s.heading_deg = 10.0;  // any constant: the plan reads standard errors, not values
  s.lat_deg = g.lat_deg;
  s.height_m = g.height_m;
  for (std::int64_t k = 0; k < frames; ++k) {
    s.counter = k;
    s.time_s = static_cast<double>(k) / rins_io::kNavRateHz;
    s.inner_counts = encoder_counts(inner.angle(s.time_s));
    s.outer_counts = encoder_counts(outer.angle(s.time_s));
    s.inner_deg = rins_io::counts_to_deg(s.inner_counts);
    s.outer_deg = rins_io::counts_to_deg(s.outer_counts);
    builder.add(s);
  }
  FrameStats stats;
  stats.nav = static_cast<std::uint64_t>(frames);
  out.series = std::move(builder).finish(stats);
  return out;
}

}  // namespace hilt::estimation
