#include "harness/report/report_plots.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/angles.hpp"
#include "harness/report/report_text.hpp"

namespace hilt::report {
namespace {

using estimation::FitLine;
using estimation::NavPoint;

constexpr int kPointsPerEvent = 300;  // decimation of each event's window...
constexpr int kPointsPerPlot = 1800;  // ...and of a plot overlaying many events
constexpr int kMinPointsPerEvent = 80;
constexpr std::size_t kLabelledEvents = 6;  // legend entries per plot; the rest are summarised
constexpr double kDataPadS = 0.2;           // data shown beyond the ends of the fit lines
constexpr double kMdegPerDeg = 1e3;
constexpr double kMmpsPerMps = 1e3;
constexpr double kUsPerS = 1e6;
constexpr const char* kRawNote = "raw data, no estimate (the reason is in the notes below)";

const char* dir_name(int dir) { return dir > 0 ? "fwd" : "bwd"; }

int points_per_event(std::size_t events) {
  return std::clamp(kPointsPerPlot / std::max(static_cast<int>(events), 1), kMinPointsPerEvent,
                    kPointsPerEvent);
}

// ---- turn-rounds ----

struct TurnRound {
  const ReportCapture* capture;
  const estimation::InnerEvent* event;
};

Plot turn_round_frame(double rate_dps, bool raw) {
  Plot plot;
  plot.title = "Turn-rounds at " + fixed(rate_dps, rate_dps < 2 ? 2 : 1) + " °/s" +
               (raw ? " (no estimate)" : "");
  plot.x_label = "time from turn-round (s)";
  plot.y_label = "normalised heading change (mdeg)";
  plot.include_zero_y = true;
  return plot;
}

std::string turn_round_label(std::size_t index, double t_s, double outer_deg, int dir_before,
                             int dir_after) {
  if (index < kLabelledEvents) {
    return "t " + fixed(t_s, 0) + " s, φout " + fixed(outer_deg, 0) + "°, " + dir_name(dir_before) +
           "→" + dir_name(dir_after);
  }
  return index == kLabelledEvents ? "and more turn-rounds" : "";
}

// The heading of the capture over [t0, t1], relative to y_ref and scaled, as points.
std::vector<PlotPoint> heading_points(const ReportCapture& capture, double t0, double t1,
                                      double t_s, double y_ref, double scale, int points) {
  return binned(capture.series().points, t0, t1, t_s, scale, points,
                [y_ref](const NavPoint& p) { return heading_change_deg(p.heading_deg, y_ref); });
}

void widen_band(Plot& plot, double x0, double x1) {
  plot.bands.back().x0 = std::min(plot.bands.back().x0, x0);
  plot.bands.back().x1 = std::max(plot.bands.back().x1, x1);
}

// An estimated turn-round: the heading with the estimator's lines before and after.
void add_turn_round(Plot& plot, const TurnRound& tr, std::size_t index, int points) {
  const estimation::InnerEvent& e = *tr.event;
  const double y_ref = line_at(e.before, e.time_s, e.time_s);
  const double scale = 2.0 / (e.cos_outer * (e.dir_after - e.dir_before)) * kMdegPerDeg;
  const double from = e.before.from_s, to = e.after.to_s;
  auto fit = [&](const FitLine& line, double a, double b) {
    return std::vector<PlotPoint>{
        {a - e.time_s, scale * heading_change_deg(line_at(line, e.time_s, a), y_ref)},
        {b - e.time_s, scale * heading_change_deg(line_at(line, e.time_s, b), y_ref)}};
  };
  plot.series.push_back({turn_round_label(index, e.time_s, e.outer_deg, e.dir_before, e.dir_after),
                         SeriesStyle::points,
                         palette_color(index),
                         heading_points(*tr.capture, from - kDataPadS, to + kDataPadS, e.time_s,
                                        y_ref, scale, points),
                         {}});
  plot.series.push_back({index == 0 ? "fits before / after (dashed)" : "",
                         SeriesStyle::dashed_line,
                         "#000000",
                         fit(e.before, from, e.time_s),
                         {}});
  plot.series.push_back({"", SeriesStyle::dashed_line, "#000000", fit(e.after, e.time_s, to), {}});
  widen_band(plot, e.ramp_start_s - e.time_s, e.ramp_end_s - e.time_s);
}

// A raw turn-round: the heading relative to the sample where the ramp starts, no fits, over the
// estimator's plot span each side of the ramp within the run's window (outer axis at rest).
void add_raw_turn_round(Plot& plot, const ReportCapture& capture, const RawTurnRound& r,
                        std::size_t index, int points) {
  const std::vector<NavPoint>& pts = capture.series().points;
  const estimation::InnerTransition& t = *r.transition;
  const estimation::InnerRun& run = capture.analysis.segmentation.inner_runs[t.run];
  const double t_s = pts[t.pivot].time_s;
  const double ramp0 = pts[t.ramp_first].time_s, ramp1 = pts[t.ramp_last].time_s;
  const double span = estimation::GyroEncoderOptions{}.plot_span_s;
  const double from = std::max(ramp0 - span, pts[run.window_first].time_s);
  const double to = std::min(ramp1 + span, pts[run.window_last].time_s);
  plot.series.push_back({turn_round_label(index, t_s, r.outer_deg, t.dir_before, t.dir_after),
                         SeriesStyle::points,
                         palette_color(index),
                         heading_points(capture, from, to, t_s, pts[t.ramp_first].heading_deg,
                                        r.normaliser * kMdegPerDeg, points),
                         {}});
  widen_band(plot, ramp0 - t_s, ramp1 - t_s);
}

// Index of the rate nearest to rate_dps (rates not empty).
std::size_t nearest_rate(const std::vector<estimation::RateStair>& rates, double rate_dps) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < rates.size(); ++i) {
    if (std::abs(rates[i].rate_dps - rate_dps) < std::abs(rates[best].rate_dps - rate_dps))
      best = i;
  }
  return best;
}

std::string stair_note(const estimation::RateStair& r) {
  return "stair " + fixed(r.stair_deg * kMdegPerDeg, 4) + " ± " +
         fixed(r.stderr_deg * kMdegPerDeg, 4) + " mdeg (" + std::to_string(r.turnrounds) +
         " turn-round" + (r.turnrounds == 1 ? "" : "s") +
         ") → stair/2ω = " + fixed(r.stair_deg / (2 * r.rate_dps) * kUsPerS, 1) + " µs";
}

// Raw turn-rounds grouped by rate as the estimator clusters them (relative tolerance).
std::vector<std::vector<RawTurnRound>> raw_rate_groups(std::vector<RawTurnRound> raw) {
  std::stable_sort(raw.begin(), raw.end(),
                   [](const auto& a, const auto& b) { return a.rate_dps < b.rate_dps; });
  const double tolerance = estimation::GyroEncoderOptions{}.rate_cluster_tolerance;
  std::vector<std::vector<RawTurnRound>> groups;
  for (const RawTurnRound& r : raw) {
    if (groups.empty() || r.rate_dps > groups.back().front().rate_dps * (1 + tolerance)) {
      groups.emplace_back();
    }
    groups.back().push_back(r);
  }
  for (auto& g : groups) {
    std::sort(g.begin(), g.end(), [](const auto& a, const auto& b) {
      return a.transition->pivot < b.transition->pivot;
    });
  }
  return groups;
}

// ---- flips ----

Plot flip_frame(double angle_deg, double rate_dps, double t_mid, bool raw) {
  Plot plot;
  plot.width_px = 360;
  plot.height_px = 300;
  plot.title = std::string("Flip ") + (angle_deg > 0 ? "+" : "") + fixed(angle_deg, 0) + "° at " +
               fixed(rate_dps, 0) + " °/s, t " + fixed(t_mid, 0) + " s" +
               (raw ? " (no estimate)" : "");
  plot.x_label = "time from mid-flip (s)";
  plot.y_label = "velocity change (mm/s)";
  plot.include_zero_y = true;
  return plot;
}

// The horizontal velocity along (east, north) over [t0, t1], relative to y_ref, in mm/s.
std::vector<PlotPoint> velocity_points(const ReportCapture& capture, double t0, double t1,
                                       double t_mid, double east, double north, double y_ref) {
  return binned(
      capture.series().points, t0, t1, t_mid, kMmpsPerMps, kPointsPerEvent,
      [=](const NavPoint& p) { return p.vel_east_mps * east + p.vel_north_mps * north - y_ref; });
}

Plot flip_plot(const ReportCapture& capture, const estimation::FlipEvent& f) {
  Plot plot = flip_frame(f.angle_deg, f.rate_dps, f.mid_s, false);
  const double y_ref = line_at(f.before, f.mid_s, f.mid_s);
  const double from = f.before.from_s, to = f.after.to_s;
  auto fit = [&](const FitLine& line, double a, double b) {
    return std::vector<PlotPoint>{{a - f.mid_s, kMmpsPerMps * (line_at(line, f.mid_s, a) - y_ref)},
                                  {b - f.mid_s, kMmpsPerMps * (line_at(line, f.mid_s, b) - y_ref)}};
  };
  plot.series.push_back({"v across outer axis",
                         SeriesStyle::line,
                         palette_color(2),
                         velocity_points(capture, from - kDataPadS, to + kDataPadS, f.mid_s,
                                         f.direction_east, f.direction_north, y_ref),
                         {}});
  plot.series.push_back(
      {"fits", SeriesStyle::dashed_line, "#000000", fit(f.before, from, f.mid_s), {}});
  plot.series.push_back({"", SeriesStyle::dashed_line, "#000000", fit(f.after, f.mid_s, to), {}});
  plot.bands.push_back({f.start_s - f.mid_s, f.end_s - f.mid_s, "flip"});
  const double dt_ga_s = f.gain_mps_per_s != 0 ? f.stair_mps / f.gain_mps_per_s : 0;
  plot.note = "Δv " + fixed(f.stair_mps * kMmpsPerMps, 3) + " mm/s → dt_ga " +
              fixed(dt_ga_s * kUsPerS, 1) + " µs";
  return plot;
}

// A raw outer move: the velocity across the outer axis (the body heading before the move)
// relative to the sample before it, no fits, over the estimator's plot span each side of the
// move, never into the next or previous one.
Plot raw_flip_plot(const ReportCapture& capture, std::size_t move_index) {
  const std::vector<NavPoint>& pts = capture.series().points;
  const std::vector<estimation::OuterMove>& moves = capture.analysis.segmentation.outer_moves;
  const estimation::OuterMove& m = moves[move_index];
  const double t0 = pts[m.first].time_s, t1 = pts[m.last].time_s, t_mid = pts[m.mid].time_s;
  const double span = estimation::GyroAccelOptions{}.plot_span_s;
  const double from =
      move_index > 0 ? std::max(t0 - span, pts[moves[move_index - 1].last].time_s) : t0 - span;
  const double to = move_index + 1 < moves.size()
                        ? std::min(t1 + span, pts[moves[move_index + 1].first].time_s)
                        : t1 + span;
  Plot plot = flip_frame(m.angle_deg, m.rate_dps, t_mid, true);
  const double psi = pts[m.first].heading_deg * kDegToRad;
  // Body x (right) at heading psi is (cos psi, -sin psi) in (east, north), as the estimator's.
  const double east = std::cos(psi), north = -std::sin(psi);
  const double y_ref = pts[m.first].vel_east_mps * east + pts[m.first].vel_north_mps * north;
  plot.series.push_back({"v across outer axis",
                         SeriesStyle::line,
                         palette_color(2),
                         velocity_points(capture, from, to, t_mid, east, north, y_ref),
                         {}});
  plot.bands.push_back({t0 - t_mid, t1 - t_mid, "flip"});
  plot.note = kRawNote;
  return plot;
}

}  // namespace

std::vector<estimation::RateStair> turn_round_stairs(const estimation::GyroEncoderResult& result) {
  std::vector<estimation::RateStair> out;
  for (const estimation::RateStair& r : result.rates) {
    if (r.turnrounds > 0) out.push_back(r);
  }
  return out;
}

std::vector<Plot> turn_round_plots(const std::vector<ReportCapture>& captures,
                                   const estimation::GyroEncoderResult& combined) {
  const std::vector<estimation::RateStair> rates = turn_round_stairs(combined);
  if (rates.empty()) return {};
  std::vector<std::vector<TurnRound>> groups(rates.size());
  for (const ReportCapture& c : captures) {
    for (const estimation::InnerEvent* e : estimated_turn_rounds(c)) {
      groups[nearest_rate(rates, e->rate_dps)].push_back({&c, e});
    }
  }
  std::vector<Plot> plots;
  for (std::size_t i = 0; i < rates.size(); ++i) {
    if (groups[i].empty()) continue;
    Plot plot = turn_round_frame(rates[i].rate_dps, false);
    plot.bands.push_back({0, 0, "turn-round"});
    const int points = points_per_event(groups[i].size());
    for (std::size_t k = 0; k < groups[i].size(); ++k)
      add_turn_round(plot, groups[i][k], k, points);
    plot.note = stair_note(rates[i]);
    plots.push_back(std::move(plot));
  }
  return plots;
}

std::vector<Plot> raw_turn_round_plots(const ReportCapture& capture) {
  std::vector<Plot> plots;
  for (const std::vector<RawTurnRound>& group : raw_rate_groups(raw_turn_rounds(capture))) {
    double rate_sum = 0;
    for (const RawTurnRound& r : group) rate_sum += r.rate_dps;
    Plot plot = turn_round_frame(rate_sum / static_cast<double>(group.size()), true);
    plot.bands.push_back({0, 0, "turn-round"});
    const int points = points_per_event(group.size());
    for (std::size_t k = 0; k < group.size(); ++k) {
      add_raw_turn_round(plot, capture, group[k], k, points);
    }
    plot.note = kRawNote;
    plots.push_back(std::move(plot));
  }
  return plots;
}

Plot stair_rate_plot(const estimation::GyroEncoderResult* estimate, const std::string& source) {
  Plot plot;
  plot.title = "Stair against inner rate";
  plot.x_label = "inner rate ω (°/s)";
  plot.y_label = "stair (mdeg)";
  plot.include_zero_x = true;
  plot.include_zero_y = true;
  PlotSeries points{"per-rate stairs ± 1σ", SeriesStyle::error_bars, palette_color(0), {}, {}};
  if (!estimate) {
    plot.series.push_back(points);
    plot.note = "no gyro-encoder estimate: no stairs, no line";
    return plot;
  }
  double max_rate = 0;
  for (const estimation::RateStair& s : turn_round_stairs(*estimate)) {
    points.points.push_back({s.rate_dps, s.stair_deg * kMdegPerDeg});
    points.y_err.push_back(s.stderr_deg * kMdegPerDeg);
    max_rate = std::max(max_rate, s.rate_dps);
  }
  plot.series.push_back(points);
  const double x1 = std::max(max_rate, 1.0) * 1.05;
  const double h_mdeg = estimate->hysteresis_deg * kMdegPerDeg;
  plot.series.push_back({"2·dt_ge·ω + h (" + source + ")",
                         SeriesStyle::line,
                         palette_color(1),
                         {{0, h_mdeg}, {x1, 2 * estimate->delay_s * x1 * kMdegPerDeg + h_mdeg}},
                         {}});
  plot.note = "dt_ge = " + fixed(estimate->delay_s * kUsPerS, 2) + " ± " +
              fixed(estimate->stderr_s * kUsPerS, 2) + " µs, h = " + fixed(h_mdeg, 4) + " ± " +
              fixed(estimate->hysteresis_stderr_deg * kMdegPerDeg, 4) + " mdeg";
  return plot;
}

std::vector<Plot> flip_plots(const ReportCapture& capture) {
  std::vector<Plot> plots;
  if (const auto& ga = capture.result().gyro_accel) {
    for (const estimation::FlipEvent& f : ga->flips) plots.push_back(flip_plot(capture, f));
  } else {
    for (std::size_t i : raw_flips(capture)) plots.push_back(raw_flip_plot(capture, i));
  }
  return plots;
}

}  // namespace hilt::report
