#include "harness/report/report_plots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace hilt::harness {
namespace {

constexpr double kRateGroupTolerance = 0.02;  // rates within 2 % are one group
constexpr int kPointsPerEvent = 300;          // decimation of each event's window...
constexpr int kPointsPerPlot = 1800;          // ...and of a plot overlaying many events
constexpr int kMinPointsPerEvent = 80;
constexpr std::size_t kLabelledEvents = 6;  // legend entries per plot; the rest are summarised
constexpr double kMaxTurnRoundSideS = 8.0;  // plotted each side of a turn-round at most
constexpr double kMaxFlipSideS = 12.0;      // and of a flip
constexpr double kDataPadS = 0.2;           // data shown beyond the ends of the fit lines
constexpr double kMdegPerDeg = 1e3;
constexpr double kMmpsPerMps = 1e3;
constexpr double kUsPerS = 1e6;

std::string fixed(double value, int decimals) {
  if (std::abs(value) < 0.5 * std::pow(10.0, -decimals)) value = 0;  // no "-0.0000"
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

const char* dir_name(int dir) { return dir > 0 ? "fwd" : "bwd"; }

// Bin means of y over [t0, t1] (absolute times), mapped to (t − t_ref, scale·(y − y_ref)).
std::vector<PlotPoint> binned(const std::vector<double>& t, const std::vector<double>& y, double t0,
                              double t1, double t_ref, double y_ref, double scale,
                              int points = kPointsPerEvent) {
  std::vector<PlotPoint> out;
  const auto i0 = static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), t0) - t.begin());
  const auto i1 = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), t1) - t.begin());
  if (i1 <= i0) return out;
  const double bin_s = std::max((t1 - t0) / std::max(points, 1), 1e-9);
  double sum_t = 0, sum_y = 0;
  int n = 0;
  double bin_end = t[i0] + bin_s;
  auto flush = [&] {
    if (n > 0) out.push_back({sum_t / n - t_ref, scale * (sum_y / n - y_ref)});
    sum_t = sum_y = 0;
    n = 0;
  };
  for (std::size_t i = i0; i < i1; ++i) {
    if (t[i] >= bin_end) {
      flush();
      bin_end = t[i] + bin_s;
    }
    sum_t += t[i];
    sum_y += y[i];
    ++n;
  }
  flush();
  return out;
}

// The fit line over [from, to] (absolute times), mapped like the data.
std::vector<PlotPoint> fit_points(const LineFit& fit, double from, double to, double t_ref,
                                  double y_ref, double scale) {
  return {{from - t_ref, scale * (fit.at(from) - y_ref)},
          {to - t_ref, scale * (fit.at(to) - y_ref)}};
}

}  // namespace

std::vector<RateStair> stairs_by_rate(const std::vector<TurnRoundEvent>& turn_rounds) {
  std::vector<const TurnRoundEvent*> sorted;
  for (const TurnRoundEvent& e : turn_rounds) sorted.push_back(&e);
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const auto* a, const auto* b) { return a->rate_dps < b->rate_dps; });
  std::vector<std::vector<const TurnRoundEvent*>> groups;
  for (const TurnRoundEvent* e : sorted) {
    if (groups.empty() || std::abs(e->rate_dps - groups.back().front()->rate_dps) >
                              kRateGroupTolerance * groups.back().front()->rate_dps) {
      groups.emplace_back();
    }
    groups.back().push_back(e);
  }
  std::vector<RateStair> out;
  for (const auto& group : groups) {
    RateStair s;
    s.events = static_cast<int>(group.size());
    double sum_rate = 0, sum = 0, sum_fit_var = 0;
    for (const TurnRoundEvent* e : group) {
      sum_rate += e->rate_dps;
      sum += e->stair_deg;
      sum_fit_var += e->stair_stderr_deg * e->stair_stderr_deg;
    }
    const double n = static_cast<double>(group.size());
    s.rate_dps = sum_rate / n;
    s.stair_deg = sum / n;
    const double fit_error = std::sqrt(sum_fit_var) / n;
    double scatter_error = 0;
    if (group.size() > 1) {
      double ss = 0;
      for (const TurnRoundEvent* e : group) ss += std::pow(e->stair_deg - s.stair_deg, 2);
      scatter_error = std::sqrt(ss / (n - 1) / n);
    }
    s.stderr_deg = std::max(fit_error, scatter_error);
    out.push_back(s);
  }
  return out;
}

std::optional<StairLine> fit_stair_line(const std::vector<RateStair>& stairs) {
  if (stairs.size() < 2) return std::nullopt;
  bool weighted = std::all_of(stairs.begin(), stairs.end(),
                              [](const RateStair& s) { return s.stderr_deg > 0; });
  // stair = a·x + h with x = 2ω: a is dt_ge.
  double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const RateStair& s : stairs) {
    const double w = weighted ? 1 / (s.stderr_deg * s.stderr_deg) : 1;
    const double x = 2 * s.rate_dps;
    sw += w;
    sx += w * x;
    sy += w * s.stair_deg;
    sxx += w * x * x;
    sxy += w * x * s.stair_deg;
  }
  const double det = sw * sxx - sx * sx;
  if (det <= 0) return std::nullopt;
  StairLine line;
  line.dt_ge_s = (sw * sxy - sx * sy) / det;
  line.h_deg = (sxx * sy - sx * sxy) / det;
  double chi2 = 0;
  for (const RateStair& s : stairs) {
    const double w = weighted ? 1 / (s.stderr_deg * s.stderr_deg) : 1;
    chi2 += w * std::pow(s.stair_deg - line.dt_ge_s * 2 * s.rate_dps - line.h_deg, 2);
  }
  const double dof = static_cast<double>(stairs.size()) - 2;
  // Formal errors, scaled up when the points scatter more than their errors say.
  const double scale =
      weighted ? (dof > 0 ? std::max(1.0, chi2 / dof) : 1.0) : (dof > 0 ? chi2 / dof : 0.0);
  line.dt_ge_stderr_s = std::sqrt(scale * sw / det);
  line.h_stderr_deg = std::sqrt(scale * sxx / det);
  line.source = "display fit of the points";
  return line;
}

std::vector<TurnRoundEvent> all_turn_rounds(const std::vector<AnalysedCapture>& captures) {
  std::vector<TurnRoundEvent> all;
  for (const AnalysedCapture& c : captures) {
    all.insert(all.end(), c.events.turn_rounds.begin(), c.events.turn_rounds.end());
  }
  return all;
}

std::vector<Plot> turn_round_plots(const std::vector<AnalysedCapture>& captures,
                                   const std::string& context) {
  std::vector<Plot> plots;
  const std::vector<RateStair> rates = stairs_by_rate(all_turn_rounds(captures));
  for (const RateStair& rate : rates) {
    Plot plot;
    plot.title = "Turn-rounds at " + fixed(rate.rate_dps, rate.rate_dps < 2 ? 2 : 1) + " °/s" +
                 (context.empty() ? "" : " (" + context + ")");
    plot.x_label = "time from turn-round (s)";
    plot.y_label = "normalised heading change (mdeg)";
    double band0 = 0, band1 = 0;
    std::size_t index = 0;
    const int points_per_event =
        std::clamp(kPointsPerPlot / std::max(rate.events, 1), kMinPointsPerEvent, kPointsPerEvent);
    for (const AnalysedCapture& capture : captures) {
      const CaptureSeries& series = capture.series;
      for (const TurnRoundEvent& e : capture.events.turn_rounds) {
        if (std::abs(e.rate_dps - rate.rate_dps) > kRateGroupTolerance * rate.rate_dps) continue;
        const std::string& color = palette_color(index);
        const double y_ref = e.before.at(e.t_s);
        const double scale = e.normaliser * kMdegPerDeg;
        std::string label;
        if (index < kLabelledEvents) {
          label = "t " + fixed(e.t_s, 0) + " s, φout " + fixed(e.outer_deg, 0) + "°, " +
                  dir_name(e.dir_before) + "→" + dir_name(e.dir_after);
        } else if (index == kLabelledEvents) {
          label = "and more turn-rounds";
        }
        const double from = std::max(e.before.t0, e.ramp_t0 - kMaxTurnRoundSideS);
        const double to = std::min(e.after.t1, e.ramp_t1 + kMaxTurnRoundSideS);
        plot.series.push_back({label,
                               SeriesStyle::points,
                               color,
                               binned(series.time_s, series.heading_deg, from - kDataPadS,
                                      to + kDataPadS, e.t_s, y_ref, scale, points_per_event),
                               {}});
        plot.series.push_back({index == 0 ? "fits before / after (dashed)" : "",
                               SeriesStyle::dashed_line,
                               "#000000",
                               fit_points(e.before, from, e.t_s, e.t_s, y_ref, scale),
                               {}});
        plot.series.push_back({"",
                               SeriesStyle::dashed_line,
                               "#000000",
                               fit_points(e.after, e.t_s, to, e.t_s, y_ref, scale),
                               {}});
        band0 = std::min(band0, e.ramp_t0 - e.t_s);
        band1 = std::max(band1, e.ramp_t1 - e.t_s);
        ++index;
      }
    }
    plot.bands.push_back({band0, band1, "turn-round"});
    plot.include_zero_y = true;
    plot.note = "stair " + fixed(rate.stair_deg * kMdegPerDeg, 4) + " ± " +
                fixed(rate.stderr_deg * kMdegPerDeg, 4) + " mdeg (" + std::to_string(rate.events) +
                " turn-round" + (rate.events == 1 ? "" : "s") +
                ") → stair/2ω = " + fixed(rate.stair_deg / (2 * rate.rate_dps) * kUsPerS, 1) +
                " µs";
    plots.push_back(std::move(plot));
  }
  return plots;
}

Plot stair_rate_plot(const std::vector<RateStair>& stairs, const std::optional<StairLine>& line,
                     const std::string& context) {
  Plot plot;
  plot.title = "Stair against inner rate" + (context.empty() ? "" : " (" + context + ")");
  plot.x_label = "inner rate ω (°/s)";
  plot.y_label = "stair (mdeg)";
  plot.include_zero_x = true;
  plot.include_zero_y = true;
  PlotSeries points{"per-rate stairs ± 1σ", SeriesStyle::error_bars, palette_color(0), {}, {}};
  double max_rate = 0;
  for (const RateStair& s : stairs) {
    points.points.push_back({s.rate_dps, s.stair_deg * kMdegPerDeg});
    points.y_err.push_back(s.stderr_deg * kMdegPerDeg);
    max_rate = std::max(max_rate, s.rate_dps);
  }
  plot.series.push_back(points);
  if (line) {
    const double x1 = std::max(max_rate, 1.0) * 1.05;
    plot.series.push_back({"2·dt_ge·ω + h (" + line->source + ")",
                           SeriesStyle::line,
                           palette_color(1),
                           {{0, line->h_deg * kMdegPerDeg},
                            {x1, (2 * line->dt_ge_s * x1 + line->h_deg) * kMdegPerDeg}},
                           {}});
    plot.note = "dt_ge = " + fixed(line->dt_ge_s * kUsPerS, 2) + " ± " +
                fixed(line->dt_ge_stderr_s * kUsPerS, 2) +
                " µs, h = " + fixed(line->h_deg * kMdegPerDeg, 4) + " ± " +
                fixed(line->h_stderr_deg * kMdegPerDeg, 4) + " mdeg";
  } else {
    plot.note = stairs.size() < 2 ? "one rate only: no line fitted" : "no line fitted";
  }
  return plot;
}

std::vector<Plot> flip_plots(const std::vector<AnalysedCapture>& captures,
                             const std::string& context) {
  std::vector<Plot> plots;
  for (const AnalysedCapture& capture : captures) {
    const CaptureSeries& series = capture.series;
    for (const FlipEvent& f : capture.events.flips) {
      Plot plot;
      plot.width_px = 360;
      plot.height_px = 300;
      plot.title = std::string("Flip ") + (f.angle_deg > 0 ? "+" : "") + fixed(f.angle_deg, 0) +
                   "° at " + fixed(f.rate_dps, 0) + " °/s, t " + fixed(f.t_mid, 0) + " s" +
                   (context.empty() ? "" : " (" + context + ")");
      if (plot.title.size() > 52) plot.title = plot.title.substr(0, plot.title.find(" ("));
      plot.x_label = "time from mid-flip (s)";
      plot.y_label = "velocity change (mm/s)";
      const double y_ref = f.before.at(f.t_mid);
      const double from = std::max(f.before.t0, f.t_start - kMaxFlipSideS);
      const double to = std::min(f.after.t1, f.t_end + kMaxFlipSideS);
      plot.series.push_back({"v across outer axis",
                             SeriesStyle::line,
                             palette_color(2),
                             binned(series.time_s, series.vel_cross_mps, from - kDataPadS,
                                    to + kDataPadS, f.t_mid, y_ref, kMmpsPerMps),
                             {}});
      plot.series.push_back({"fits",
                             SeriesStyle::dashed_line,
                             "#000000",
                             fit_points(f.before, from, f.t_mid, f.t_mid, y_ref, kMmpsPerMps),
                             {}});
      plot.series.push_back({"",
                             SeriesStyle::dashed_line,
                             "#000000",
                             fit_points(f.after, f.t_mid, to, f.t_mid, y_ref, kMmpsPerMps),
                             {}});
      plot.bands.push_back({f.t_start - f.t_mid, f.t_end - f.t_mid, "flip"});
      plot.include_zero_y = true;
      plot.note = "Δv " + fixed(f.step_mps * kMmpsPerMps, 3) + " mm/s → dt_ga " +
                  fixed(f.dt_ga_s * kUsPerS, 1) + " µs";
      plots.push_back(std::move(plot));
    }
  }
  return plots;
}

std::vector<ReportSection> capture_sections(const std::vector<AnalysedCapture>& captures,
                                            const CaptureSectionOptions& options) {
  const std::string& ctx = options.context;
  std::string of_capture;
  for (const AnalysedCapture& c : captures) {
    of_capture += (of_capture.empty() ? " Captures: " : ", ") + c.name;
  }
  if (!of_capture.empty()) of_capture += ".";
  std::vector<ReportSection> sections;

  ReportSection heading;
  heading.title = "Heading around the turn-rounds" + (ctx.empty() ? "" : " — " + ctx);
  const bool estimator_turn_rounds =
      !captures.empty() && std::all_of(captures.begin(), captures.end(),
                                       [](const auto& c) { return c.estimator_turn_rounds; });
  const bool estimator_flips =
      !captures.empty() && std::all_of(captures.begin(), captures.end(),
                                       [](const auto& c) { return c.estimator_flips; });
  heading.text =
      "Heading of the body frame around each reversal of the inner axis, relative to the level "
      "before it and normalised by the reversal's direction and cos φ_out, so that a positive "
      "step is 2·ω·dt_ge + h for every turn-round. Dashed: " +
      std::string(estimator_turn_rounds
                      ? "the estimation library's fitted heading before and after (its joint "
                        "model, drawn as lines)"
                      : "straight-line display fits over the windows before and after") +
      ", extrapolated to the turn-round; the shaded transient is left out." + of_capture;
  heading.plots = turn_round_plots(captures, "");
  for (const AnalysedCapture& c : captures) {
    const rins::LinkStats& st = c.series.stats;
    const double duration_s =
        c.series.size() > 1 ? c.series.time_s.back() - c.series.time_s.front() : 0.0;
    heading.notes.push_back(c.name + ": " + std::to_string(st.nav) + " NAV frames over " +
                            fixed(duration_s, 1) + " s, " + std::to_string(st.crc_errors) +
                            " CRC errors, " + std::to_string(st.counter_gaps) + " counter gaps, " +
                            std::to_string(st.bytes_skipped) + " bytes skipped; " +
                            std::to_string(c.events.turn_rounds.size()) + " turn-rounds, " +
                            std::to_string(c.events.flips.size()) + " flips plotted");
  }
  for (const AnalysedCapture& c : captures) {
    for (const std::string& note : c.turn_round_notes)
      heading.notes.push_back(c.name + ": " + note);
  }
  if (heading.plots.empty()) heading.notes.push_back("No turn-rounds of the inner axis found.");
  sections.push_back(std::move(heading));

  ReportSection stair;
  stair.title = "Stair against rate" + (ctx.empty() ? "" : " — " + ctx);
  stair.text =
      "Mean normalised stair at each inner rate with its standard error, and the line "
      "stair = 2·dt_ge·ω + h: slope 2·dt_ge, intercept h (encoder hysteresis). A stair that does "
      "not scale with the rate shows up as points off the line.";
  const std::vector<RateStair> rates =
      options.rates ? *options.rates : stairs_by_rate(all_turn_rounds(captures));
  std::optional<StairLine> line = options.line ? options.line : fit_stair_line(rates);
  stair.plots.push_back(stair_rate_plot(rates, line, ""));
  for (const RateStair& r : rates) {
    stair.notes.push_back(fixed(r.rate_dps, 2) + " °/s: stair " +
                          fixed(r.stair_deg * kMdegPerDeg, 4) + " ± " +
                          fixed(r.stderr_deg * kMdegPerDeg, 4) + " mdeg over " +
                          std::to_string(r.events) + " turn-round(s)");
  }
  sections.push_back(std::move(stair));

  ReportSection flips;
  flips.title = "Velocity around the outer flips" + (ctx.empty() ? "" : " — " + ctx);
  flips.text =
      "Horizontal velocity across the outer axis (east at East-North-Up) around each flip, "
      "relative to the level before it. Dashed: " +
      std::string(estimator_flips ? "the estimation library's fitted velocity before and after"
                                  : "straight-line display fits before and after") +
      ", extrapolated to mid-flip; the step is g·Δθ·dt_ga plus an accelerometer-bias term that "
      "does not change sign with the flip direction, so flips of both directions are averaged.";
  flips.plots = flip_plots(captures, "");
  if (flips.plots.empty()) flips.notes.push_back("No outer flips found.");
  double up_sum = 0, down_sum = 0;
  int up = 0, down = 0;
  for (const AnalysedCapture& capture : captures) {
    for (const FlipEvent& f : capture.events.flips) {
      (f.angle_deg > 0 ? up_sum : down_sum) += f.dt_ga_s;
      (f.angle_deg > 0 ? up : down)++;
    }
  }
  if (up > 0 && down > 0) {
    flips.notes.push_back("Mean of the up-flip and down-flip means (bias term cancels): dt_ga " +
                          fixed(0.5 * (up_sum / up + down_sum / down) * kUsPerS, 1) + " µs (" +
                          (estimator_flips ? "estimator's flips, " : "display fits, ") +
                          std::to_string(up + down) + " flips).");
  }
  for (const AnalysedCapture& c : captures) {
    for (const std::string& note : c.flip_notes) flips.notes.push_back(c.name + ": " + note);
  }
  sections.push_back(std::move(flips));
  return sections;
}

}  // namespace hilt::harness
