#include "estimation/segmentation.hpp"

#include <algorithm>
#include <cmath>

#include "core/angles.hpp"
#include "estimation/frame_periods.hpp"
#include "rins_io/messages.hpp"

namespace hilt::estimation {
namespace {

constexpr double kDegPerCount = 360.0 / rins_io::kEncoderCountsPerRev;
double frames_between(const NavPoint& a, const NavPoint& b) noexcept {
  return frame_periods(b.time_s - a.time_s);
}

// The longest stretch over samples [first, last] without a NAV point, beyond one frame period.
double nav_gap_s(const std::vector<NavPoint>& pts, std::size_t first, std::size_t last) noexcept {
  double gap = 0;
  for (std::size_t k = first + 1; k <= last && k < pts.size(); ++k) {
    gap = std::max(gap, pts[k].time_s - pts[k - 1].time_s);
  }
  return std::max(0.0, gap - 1.0 / rins_io::kNavRateHz);
}

// Motions of the two axes overlap when they share more than a few samples: back-to-back moves
// touch by a sample or two because the encoders are read with their own delays (up to 10 ms).
bool overlap(std::size_t a0, std::size_t a1, std::size_t b0, std::size_t b1) noexcept {
  constexpr std::size_t kTouchSamples = 3;
  const std::size_t lo = std::max(a0, b0), hi = std::min(a1, b1);
  return hi > lo + kTouchSamples;
}

struct Motion {
  std::size_t first, last;  // rest sample before, last moving sample
};

// Maximal intervals of motion of one axis; pauses shorter than merge_rest_s are merged.
std::vector<Motion> find_motion(const std::vector<NavPoint>& pts, const std::vector<double>& deg,
                                const SegmentationOptions& opt) {
  std::vector<Motion> out;
  const double threshold_deg = opt.rest_counts_per_frame * kDegPerCount;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const double frames = frames_between(pts[i - 1], pts[i]);
    if (std::abs(deg[i] - deg[i - 1]) <= threshold_deg * frames) continue;
    if (!out.empty() && pts[i - 1].time_s - pts[out.back().last].time_s < opt.merge_rest_s) {
      out.back().last = i;
    } else {
      out.push_back({i - 1, i});
    }
  }
  return out;
}

double rate_of_interval(const std::vector<NavPoint>& pts, const std::vector<double>& deg,
                        std::size_t i) noexcept {
  return (deg[i] - deg[i - 1]) / (pts[i].time_s - pts[i - 1].time_s);
}

// Median |rate| over the middle half of the intervals (first, last].
double plateau_rate(const std::vector<NavPoint>& pts, const std::vector<double>& deg,
                    std::size_t first, std::size_t last) {
  const std::size_t n = last - first;
  if (n == 0) return 0;
  const std::size_t a = first + 1 + n / 4, b = std::max(a + 1, first + 1 + (3 * n) / 4);
  std::vector<double> rates;
  rates.reserve(b - a);
  for (std::size_t i = a; i < b && i <= last; ++i) {
    rates.push_back(std::abs(rate_of_interval(pts, deg, i)));
  }
  if (rates.empty()) return 0;
  auto mid = rates.begin() + static_cast<std::ptrdiff_t>(rates.size() / 2);
  std::nth_element(rates.begin(), mid, rates.end());
  return *mid;
}

void find_cruise(const std::vector<NavPoint>& pts, const std::vector<double>& deg,
                 const SegmentationOptions& opt, InnerPass& pass) {
  pass.rate_dps = plateau_rate(pts, deg, pass.first, pass.last);
  if (pass.rate_dps <= 0) return;
  const double tol = std::max(opt.rate_tolerance * pass.rate_dps, opt.rate_tolerance_dps);
  auto in_band = [&](std::size_t i) {
    return std::abs(std::abs(rate_of_interval(pts, deg, i)) - pass.rate_dps) <= tol;
  };
  std::size_t i0 = pass.first + 1;
  while (i0 <= pass.last && !in_band(i0)) ++i0;
  std::size_t i1 = pass.last;
  while (i1 > i0 && !in_band(i1)) --i1;
  if (i0 > pass.last) return;
  const double t0 = pts[i0 - 1].time_s + opt.transient_margin_s;
  const double t1 = pts[i1].time_s - opt.transient_margin_s;
  if (t1 - t0 < opt.min_cruise_s) return;
  std::size_t c0 = i0 - 1;
  while (pts[c0].time_s < t0) ++c0;
  std::size_t c1 = i1;
  while (pts[c1].time_s > t1) --c1;
  pass.cruise_first = c0;
  pass.cruise_last = c1;
  // The mean rate over the cruise is finer than the median of single intervals (quantisation).
  pass.rate_dps = std::abs(deg[c1] - deg[c0]) / (pts[c1].time_s - pts[c0].time_s);
}

// Splits an inner motion into passes at its reversals; the apex is the extreme sample between
// the last clearly moving interval of one sign and the first of the other.
std::vector<std::size_t> reversal_apexes(const std::vector<NavPoint>& pts,
                                         const std::vector<double>& deg, const Motion& m,
                                         const SegmentationOptions& opt) {
  std::vector<std::size_t> apexes;
  const double clear_deg = 4.0 * opt.rest_counts_per_frame * kDegPerCount;
  int sign = 0;
  std::size_t last_of_sign = m.first;
  for (std::size_t i = m.first + 1; i <= m.last; ++i) {
    const double d = deg[i] - deg[i - 1];
    if (std::abs(d) <= clear_deg * frames_between(pts[i - 1], pts[i])) continue;
    const int s = d > 0 ? 1 : -1;
    if (sign != 0 && s != sign) {
      std::size_t apex = last_of_sign;
      for (std::size_t k = last_of_sign; k < i; ++k) {
        if (sign > 0 ? deg[k] > deg[apex] : deg[k] < deg[apex]) apex = k;
      }
      apexes.push_back(apex);
    }
    sign = s;
    last_of_sign = i;
  }
  return apexes;
}

// When the outer axis crossed the move's half angle: the time of the mid sample, or, when NAV was
// missing just before it, interpolated over that gap (taking the sample after a 1 s gap moved the
// flip's step by up to 1 s against the sides' slopes).
double half_angle_time(const std::vector<NavPoint>& pts, const std::vector<double>& outer,
                       const OuterMove& move) noexcept {
  const std::size_t k = move.mid;
  if (k == move.first || frames_between(pts[k - 1], pts[k]) < 2.0) return pts[k].time_s;
  const double half = std::abs(move.angle_deg) / 2;
  const double a0 = std::abs(outer[k - 1] - outer[move.first]);
  const double a1 = std::abs(outer[k] - outer[move.first]);
  const double f = a1 > a0 ? std::clamp((half - a0) / (a1 - a0), 0.0, 1.0) : 1.0;
  return pts[k - 1].time_s + f * (pts[k].time_s - pts[k - 1].time_s);
}

// One outer motion as a move: angle, start, rate, mid sample, and whether the inner axis moved too.
OuterMove outer_move(const std::vector<NavPoint>& pts, const EncoderTracks& tracks, const Motion& m,
                     const std::vector<Motion>& inner_motion) {
  const std::vector<double>& outer = tracks.outer_deg;
  OuterMove move;
  move.first = m.first;
  move.last = std::min(m.last, pts.size() - 1);
  move.angle_deg = outer[move.last] - outer[move.first];
  move.start_deg = wrap_360(outer[move.first]);
  move.rate_dps = plateau_rate(pts, outer, move.first, move.last);
  move.inner_deg = wrap_360(tracks.inner_deg[move.first]);
  move.mid = move.first;
  while (move.mid < move.last &&
         std::abs(outer[move.mid] - outer[move.first]) < std::abs(move.angle_deg) / 2) {
    ++move.mid;
  }
  move.mid_s = half_angle_time(pts, outer, move);
  for (const Motion& im : inner_motion) {
    if (overlap(im.first, im.last, move.first, move.last)) move.inner_moved = true;
  }
  // A gap in the cruise costs the flip little (its half-angle time is interpolated, the bias
  // integrals take the midpoint over the gap); one over a quarter of the move hides its profile.
  move.nav_gap_s = nav_gap_s(pts, move.first, move.last);
  move.hidden = move.nav_gap_s > 0.25 * (pts[move.last].time_s - pts[move.first].time_s);
  return move;
}

// Heading window of inner motion r: padded with up to 2 s of rest, never into outer motion or
// another run. The scheme moves one gimbal right after the other, so an outer move may touch the
// run by a sample or two (overlap() allows it): it still bounds the window. Padding into the outer
// motion let cos(phi_out) change under the inner encoder's error at the stop angle.
void set_heading_window(const std::vector<NavPoint>& pts, const std::vector<Motion>& inner_motion,
                        std::size_t r, const std::vector<OuterMove>& outer_moves, InnerRun& run) {
  constexpr double kRestPadS = 2.0;
  const Motion& m = inner_motion[r];
  std::size_t lo = m.first, hi = m.last;
  std::size_t lo_limit = r > 0 ? inner_motion[r - 1].last : 0;
  std::size_t hi_limit = r + 1 < inner_motion.size() ? inner_motion[r + 1].first : pts.size() - 1;
  for (const OuterMove& om : outer_moves) {
    if (om.last < m.last) lo_limit = std::max(lo_limit, om.last);
    if (om.first > m.first) hi_limit = std::min(hi_limit, om.first);
  }
  while (lo > lo_limit && pts[m.first].time_s - pts[lo - 1].time_s <= kRestPadS) --lo;
  while (hi < hi_limit && pts[hi + 1].time_s - pts[m.last].time_s <= kRestPadS) ++hi;
  run.window_first = lo;
  run.window_last = hi;
}

// The passes between consecutive bounds (motion start, reversal apexes, motion end), appended to
// seg.passes with their cruise.
void add_passes(const std::vector<NavPoint>& pts, const std::vector<double>& inner,
                const std::vector<std::size_t>& bounds, const SegmentationOptions& opt,
                InnerRun& run, Segmentation& seg) {
  run.first_pass = static_cast<int>(seg.passes.size());
  for (std::size_t k = 0; k + 1 < bounds.size(); ++k) {
    InnerPass pass;
    pass.first = bounds[k];
    pass.last = bounds[k + 1];
    pass.direction = inner[pass.last] >= inner[pass.first] ? 1 : -1;
    pass.outer_deg = run.outer_deg;
    find_cruise(pts, inner, opt, pass);
    seg.passes.push_back(pass);
  }
  run.pass_count = static_cast<int>(bounds.size() - 1);
}

// Transition k of a run (0: the start from rest, pass_count: the stop, else the turn-round between
// passes k-1 and k); usable only when both sides have a plateau or rest, within the capture,
// without outer motion and with NAV over the whole ramp.
InnerTransition transition(const std::vector<NavPoint>& pts, const Segmentation& seg,
                           const InnerRun& run, std::size_t run_index,
                           const std::vector<std::size_t>& bounds, int k, bool outer_moved,
                           const SegmentationOptions& opt) {
  const std::size_t sample_count = pts.size();
  auto signed_rate = [&](int p) {
    const InnerPass& pass = seg.passes[static_cast<std::size_t>(p)];
    return pass.direction * pass.rate_dps;
  };
  InnerTransition t;
  t.run = run_index;
  t.pass_before = k > 0 ? run.first_pass + k - 1 : -1;
  t.pass_after = k < run.pass_count ? run.first_pass + k : -1;
  t.kind = k == 0                ? TransitionKind::kStart
           : k == run.pass_count ? TransitionKind::kStop
                                 : TransitionKind::kTurnRound;
  t.pivot = bounds[static_cast<std::size_t>(k)];
  bool plateaus = true;
  if (t.pass_before >= 0) {
    const InnerPass& b = seg.passes[static_cast<std::size_t>(t.pass_before)];
    t.dir_before = b.direction;
    t.rate_before_dps = signed_rate(t.pass_before);
    t.ramp_first = b.cruise_last;
    if (!b.has_cruise()) plateaus = false;
  } else {
    t.ramp_first = run.first;
    if (run.first == 0) plateaus = false;  // the capture starts in motion: no rest before
  }
  if (t.pass_after >= 0) {
    const InnerPass& a = seg.passes[static_cast<std::size_t>(t.pass_after)];
    t.dir_after = a.direction;
    t.rate_after_dps = signed_rate(t.pass_after);
    t.ramp_last = a.cruise_first;
    if (!a.has_cruise()) plateaus = false;
  } else {
    t.ramp_last = run.last;
    if (run.last + 1 >= sample_count) plateaus = false;  // the capture ends in motion
  }
  if (!plateaus) {
    t.ramp_first = std::min(t.pivot, t.ramp_first);
    t.ramp_last = std::max(t.pivot, t.ramp_last == kNoIndex ? t.pivot : t.ramp_last);
  }
  t.nav_gap_s = nav_gap_s(pts, t.ramp_first, t.ramp_last);
  t.why_unusable = outer_moved                       ? Unusable::kOuterMoved
                   : !plateaus                       ? Unusable::kNoPlateau
                   : t.nav_gap_s > opt.max_nav_gap_s ? Unusable::kNavGap
                                                     : Unusable::kNo;
  return t;
}

// Inner motion r: its run, passes and transitions, appended to seg.
void add_inner_run(const std::vector<NavPoint>& pts, const EncoderTracks& tracks,
                   const std::vector<Motion>& inner_motion, std::size_t r,
                   const SegmentationOptions& opt, Segmentation& seg) {
  const std::vector<double>& inner = tracks.inner_deg;
  const Motion& m = inner_motion[r];
  InnerRun run;
  run.first = m.first;
  run.last = m.last;
  // The outer angle from the run's middle: a burst of missing NAV may leave its first sample inside
  // the outer move before it (the last point before the gap), which gave cos(phi_out) 2 % off.
  run.outer_deg = wrap_360(tracks.outer_deg[m.first + (m.last - m.first) / 2]);
  bool outer_moved = false;
  for (const OuterMove& om : seg.outer_moves) {
    if (overlap(om.first, om.last, m.first, m.last)) outer_moved = true;
  }
  set_heading_window(pts, inner_motion, r, seg.outer_moves, run);

  std::vector<std::size_t> bounds{m.first};
  for (std::size_t apex : reversal_apexes(pts, inner, m, opt)) bounds.push_back(apex);
  bounds.push_back(m.last);
  add_passes(pts, inner, bounds, opt, run, seg);
  const std::size_t run_index = seg.inner_runs.size();
  seg.inner_runs.push_back(run);
  for (int k = 0; k <= run.pass_count; ++k) {
    seg.transitions.push_back(transition(pts, seg, run, run_index, bounds, k, outer_moved, opt));
  }
}

}  // namespace

const char* transition_name(TransitionKind kind) noexcept {
  switch (kind) {
    case TransitionKind::kTurnRound:
      return "turn_round";
    case TransitionKind::kStart:
      return "start";
    case TransitionKind::kStop:
      return "stop";
  }
  return "?";
}

std::string SegmentationOptions::validate() const {
  if (!(rest_counts_per_frame > 0)) return "rest_counts_per_frame must be > 0";
  if (!(merge_rest_s >= 0)) return "merge_rest_s must be >= 0";
  if (!(rate_tolerance > 0 && rate_tolerance < 0.5)) return "rate_tolerance must be in (0, 0.5)";
  if (!(rate_tolerance_dps >= 0)) return "rate_tolerance_dps must be >= 0";
  if (!(transient_margin_s >= 0)) return "transient_margin_s must be >= 0";
  if (!(min_cruise_s > 0)) return "min_cruise_s must be > 0";
  if (!(max_nav_gap_s > 0)) return "max_nav_gap_s must be > 0";
  return {};
}

Segmentation segment(const CaptureSeries& series, const SegmentationOptions& opt) {
  Segmentation seg;
  const std::vector<NavPoint>& pts = series.points;
  const EncoderTracks& tracks = series.encoders;
  if (pts.size() < 3) return seg;
  const std::vector<Motion> inner_motion = find_motion(pts, tracks.inner_deg, opt);
  const std::vector<Motion> outer_motion = find_motion(pts, tracks.outer_deg, opt);
  for (const Motion& m : outer_motion) {
    seg.outer_moves.push_back(outer_move(pts, tracks, m, inner_motion));
  }
  for (std::size_t r = 0; r < inner_motion.size(); ++r)
    add_inner_run(pts, tracks, inner_motion, r, opt, seg);
  return seg;
}

}  // namespace hilt::estimation
