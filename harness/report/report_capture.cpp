#include "harness/report/report_capture.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "core/angles.hpp"
#include "core/error.hpp"
#include "estimation/gravity.hpp"
#include "rins_io/capture_reader.hpp"

namespace hilt::harness {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kMinSegmentAngleDeg = 1.0;  // shorter "motions" are encoder noise or hysteresis
constexpr double kMinFlipAngleDeg = 90.0;    // smaller outer moves are not flips
constexpr double kMinHeadingCosine = 0.5;    // below, the heading barely sees the inner encoder

class Unwrapper {
 public:
  double unwrap(double deg) noexcept {
    if (!started_) {
      started_ = true;
      last_raw_ = deg;
      last_ = deg;
      return deg;
    }
    last_ += wrap_180(deg - last_raw_);
    last_raw_ = deg;
    return last_;
  }

 private:
  bool started_ = false;
  double last_raw_ = 0;
  double last_ = 0;
};

class SeriesBuilder final : public rins::NavSampleHandler {
 public:
  explicit SeriesBuilder(CaptureSeries& out) : out_(out) {}
  void on_nav(const rins::NavSample& s) override {
    if (out_.time_s.empty()) {
      out_.lat_deg = s.lat_deg;
      out_.height_m = s.height_m;
    }
    out_.time_s.push_back(s.time_s);
    out_.heading_deg.push_back(heading_.unwrap(s.heading_deg));
    const double psi = s.heading_deg * kDegToRad;
    // Body x (right) at heading psi is (cos psi, -sin psi) in (east, north).
    out_.vel_cross_mps.push_back(s.vel_east_mps * std::cos(psi) - s.vel_north_mps * std::sin(psi));
    out_.inner_deg.push_back(inner_.unwrap(s.inner_deg));
    out_.outer_deg.push_back(outer_.unwrap(s.outer_deg));
  }

 private:
  CaptureSeries& out_;
  Unwrapper heading_, inner_, outer_;
};

// A run of samples in which one axis moves in one direction.
struct Segment {
  std::size_t first = 0;
  std::size_t last = 0;
  int dir = 0;
  double plateau_dps = 0;
  std::size_t cruise_first = 0;
  std::size_t cruise_last = 0;
  double angle_deg = 0;
};

std::vector<double> rates_dps(const std::vector<double>& t, const std::vector<double>& angle) {
  const std::size_t n = t.size();
  std::vector<double> rate(n, 0.0);
  if (n < 2) return rate;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1;
    const std::size_t b = i + 1 == n ? n - 1 : i + 1;
    const double dt = t[b] - t[a];
    rate[i] = dt > 0 ? (angle[b] - angle[a]) / dt : 0.0;
  }
  return rate;
}

std::vector<Segment> motion_segments(const std::vector<double>& t, const std::vector<double>& angle,
                                     const EventOptions& options) {
  const std::vector<double> rate = rates_dps(t, angle);
  std::vector<Segment> raw;
  for (std::size_t i = 0; i < rate.size(); ++i) {
    const int dir = rate[i] > options.moving_rate_dps    ? 1
                    : rate[i] < -options.moving_rate_dps ? -1
                                                         : 0;
    if (dir == 0) continue;
    if (!raw.empty() && raw.back().dir == dir && raw.back().last + 1 == i) {
      raw.back().last = i;
    } else {
      raw.push_back({i, i, dir});
    }
  }
  // Drop twitches, then join what a dropped frame or a twitch split.
  std::vector<Segment> segments;
  for (const Segment& s : raw) {
    if (std::abs(angle[s.last] - angle[s.first]) < kMinSegmentAngleDeg) continue;
    if (!segments.empty() && segments.back().dir == s.dir &&
        t[s.first] - t[segments.back().last] < options.max_turn_gap_s) {
      segments.back().last = s.last;
    } else {
      segments.push_back(s);
    }
  }
  for (Segment& s : segments) {
    std::vector<double> speeds;
    for (std::size_t i = s.first; i <= s.last; ++i) speeds.push_back(std::abs(rate[i]));
    std::nth_element(speeds.begin(), speeds.begin() + speeds.size() / 2, speeds.end());
    s.plateau_dps = speeds[speeds.size() / 2];
    s.cruise_first = s.last;
    s.cruise_last = s.first;
    for (std::size_t i = s.first; i <= s.last; ++i) {
      if (std::abs(rate[i]) >= options.cruise_fraction * s.plateau_dps) {
        s.cruise_first = std::min(s.cruise_first, i);
        s.cruise_last = std::max(s.cruise_last, i);
      }
    }
    s.angle_deg = angle[s.last] - angle[s.first];
  }
  return segments;
}

bool overlaps(const std::vector<Segment>& segments, const std::vector<double>& t, double t0,
              double t1) {
  return std::any_of(segments.begin(), segments.end(),
                     [&](const Segment& s) { return t[s.first] < t1 && t[s.last] > t0; });
}

}  // namespace

CaptureSeries to_capture_series(const std::vector<rins::NavSample>& samples) {
  CaptureSeries series;
  SeriesBuilder builder(series);
  for (const rins::NavSample& s : samples) builder.on_nav(s);
  series.stats.nav = samples.size();
  return series;
}

CaptureSeries load_capture_series(const std::filesystem::path& path) {
  CaptureSeries series;
  SeriesBuilder builder(series);
  series.stats = rins::read_capture(path, builder);
  return series;
}

AnalysedCapture analyse_capture(const std::filesystem::path& path, const EventOptions& options) {
  AnalysedCapture capture;
  capture.name = path.string();
  capture.series = load_capture_series(path);
  capture.events = find_capture_events(capture.series, options);
  return capture;
}

LineFit fit_line(const std::vector<double>& t, const std::vector<double>& y, double t0, double t1,
                 double t_ref) {
  LineFit fit;
  fit.t_ref = t_ref;
  fit.t0 = t0;
  fit.t1 = t1;
  const auto i0 = static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), t0) - t.begin());
  const auto i1 = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), t1) - t.begin());
  if (i1 < i0 + 2) return fit;
  const double n = static_cast<double>(i1 - i0);
  double sx = 0, sy = 0;
  for (std::size_t i = i0; i < i1; ++i) {
    sx += t[i] - t_ref;
    sy += y[i];
  }
  const double mx = sx / n, my = sy / n;
  double sxx = 0, sxy = 0;
  for (std::size_t i = i0; i < i1; ++i) {
    const double dx = t[i] - t_ref - mx;
    sxx += dx * dx;
    sxy += dx * (y[i] - my);
  }
  if (sxx <= 0) return fit;
  fit.slope = sxy / sxx;
  fit.level = my - fit.slope * mx;
  double rss = 0;
  for (std::size_t i = i0; i < i1; ++i) {
    const double r = y[i] - fit.level - fit.slope * (t[i] - t_ref);
    rss += r * r;
  }
  const double sigma2 = n > 2 ? rss / (n - 2) : 0;
  fit.level_stderr = std::sqrt(sigma2 * (1 / n + mx * mx / sxx));
  fit.n = static_cast<int>(n);
  return fit;
}

CaptureEvents find_capture_events(const CaptureSeries& series, const EventOptions& options) {
  CaptureEvents events;
  events.gravity_mps2 = estimation::wgs84_gravity_mps2(series.lat_deg, series.height_m);
  const std::vector<double>& t = series.time_s;
  if (t.size() < 3) return events;
  const std::vector<Segment> inner = motion_segments(t, series.inner_deg, options);
  const std::vector<Segment> outer = motion_segments(t, series.outer_deg, options);

  for (std::size_t k = 0; k + 1 < inner.size(); ++k) {
    const Segment& a = inner[k];
    const Segment& b = inner[k + 1];
    if (a.dir != -b.dir || t[b.first] - t[a.last] > options.max_turn_gap_s) continue;
    if (overlaps(outer, t, t[a.cruise_last], t[b.cruise_first])) continue;
    TurnRoundEvent e;
    e.t_s = 0.5 * (t[a.last] + t[b.first]);
    e.rate_dps = 0.5 * (a.plateau_dps + b.plateau_dps);
    e.dir_before = a.dir;
    e.dir_after = b.dir;
    e.outer_deg = std::fmod(std::fmod(series.outer_deg[a.last], 360.0) + 360.0, 360.0);
    const double c = std::cos(e.outer_deg * kDegToRad);
    if (std::abs(c) < kMinHeadingCosine) continue;
    e.ramp_t0 = t[a.cruise_last];
    e.ramp_t1 = t[b.cruise_first];
    const double before_t1 = e.ramp_t0 - options.margin_s;
    const double before_t0 =
        std::max(before_t1 - options.fit_window_s, t[a.cruise_first] + options.margin_s);
    const double after_t0 = e.ramp_t1 + options.margin_s;
    const double after_t1 =
        std::min(after_t0 + options.fit_window_s, t[b.cruise_last] - options.margin_s);
    e.before = fit_line(t, series.heading_deg, before_t0, before_t1, e.t_s);
    e.after = fit_line(t, series.heading_deg, after_t0, after_t1, e.t_s);
    if (e.before.n < options.min_fit_samples || e.after.n < options.min_fit_samples) continue;
    e.step_deg = e.after.level - e.before.level;
    e.normaliser = 2.0 / (c * (e.dir_after - e.dir_before));
    e.stair_deg = e.step_deg * e.normaliser;
    e.stair_stderr_deg =
        std::abs(e.normaliser) * std::hypot(e.before.level_stderr, e.after.level_stderr);
    events.turn_rounds.push_back(e);
  }

  for (const Segment& s : outer) {
    if (std::abs(s.angle_deg) < kMinFlipAngleDeg) continue;
    FlipEvent f;
    f.t_start = t[s.first];
    f.t_end = t[s.last];
    f.t_mid = 0.5 * (f.t_start + f.t_end);
    f.angle_deg = s.angle_deg;
    f.rate_dps = s.plateau_dps;
    const double before_t1 = f.t_start - options.margin_s;
    const double after_t0 = f.t_end + options.margin_s;
    f.before =
        fit_line(t, series.vel_cross_mps, before_t1 - options.fit_window_s, before_t1, f.t_mid);
    f.after = fit_line(t, series.vel_cross_mps, after_t0, after_t0 + options.fit_window_s, f.t_mid);
    if (f.before.n < options.min_fit_samples || f.after.n < options.min_fit_samples) continue;
    f.step_mps = f.after.level - f.before.level;
    f.step_stderr_mps = std::hypot(f.before.level_stderr, f.after.level_stderr);
    f.dt_ga_s = f.step_mps / (events.gravity_mps2 * f.angle_deg * kDegToRad);
    events.flips.push_back(f);
  }
  return events;
}

}  // namespace hilt::harness
