#include "harness/report/report_capture.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "core/angles.hpp"
#include "estimation/rate_linearity.hpp"

namespace hilt::report {
namespace {

bool is_turn_round(const estimation::InnerEvent& e) noexcept {
  return e.kind == estimation::transition_name(estimation::TransitionKind::kTurnRound) &&
         e.dir_after != e.dir_before && e.cos_outer != 0;
}

}  // namespace

ReportCapture analyse_for_report(estimation::CaptureSeries series, std::string name) {
  ReportCapture capture;
  capture.name = std::move(name);
  if (series.points.empty()) {
    capture.analysis.series = std::move(series);
    capture.analysis.result.frames = capture.analysis.series.frames;
    capture.analysis.result.gyro_encoder_reason = kNoFramesReason;
    capture.analysis.result.gyro_accel_reason = kNoFramesReason;
    return capture;
  }
  capture.analysis = estimation::analyze_series_in_full(std::move(series));
  return capture;
}

ReportCapture load_report_capture(const std::filesystem::path& path, std::string name) {
  return analyse_for_report(estimation::load_series(path), std::move(name));
}

std::optional<estimation::GyroEncoderResult> combined_gyro_encoder(
    const std::vector<ReportCapture>& captures) {
  std::vector<const estimation::GyroEncoderResult*> results;
  for (const ReportCapture& c : captures) {
    if (c.result().gyro_encoder) results.push_back(&*c.result().gyro_encoder);
  }
  if (results.empty()) return std::nullopt;
  if (results.size() == 1) return *results.front();
  estimation::GyroEncoderResult combined;
  for (const estimation::GyroEncoderResult* r : results) {
    combined.events.insert(combined.events.end(), r->events.begin(), r->events.end());
  }
  estimation::fit_across_rates(combined, estimation::GyroEncoderOptions{});
  return combined;
}

std::vector<const estimation::InnerEvent*> estimated_turn_rounds(const ReportCapture& capture) {
  std::vector<const estimation::InnerEvent*> out;
  if (!capture.result().gyro_encoder) return out;
  for (const estimation::InnerEvent& e : capture.result().gyro_encoder->events) {
    if (is_turn_round(e)) out.push_back(&e);
  }
  return out;
}

std::vector<RawTurnRound> raw_turn_rounds(const ReportCapture& capture) {
  std::vector<RawTurnRound> out;
  if (capture.result().gyro_encoder) return out;
  const estimation::Segmentation& seg = capture.analysis.segmentation;
  const double min_cos = estimation::GyroEncoderOptions{}.min_abs_cos_outer;
  for (const estimation::InnerTransition& t : seg.transitions) {
    if (t.kind != estimation::TransitionKind::kTurnRound || t.dir_after == t.dir_before) continue;
    const double outer_deg = seg.inner_runs[t.run].outer_deg;
    const double c = std::cos(outer_deg * kDegToRad);
    if (std::abs(c) < min_cos) continue;
    out.push_back({&t, 0.5 * (std::abs(t.rate_before_dps) + std::abs(t.rate_after_dps)), outer_deg,
                   2.0 / (c * (t.dir_after - t.dir_before))});
  }
  return out;
}

std::vector<std::size_t> raw_flips(const ReportCapture& capture) {
  std::vector<std::size_t> out;
  if (capture.result().gyro_accel) return out;
  const double min_angle = estimation::GyroAccelOptions{}.min_angle_deg;
  const std::vector<estimation::OuterMove>& moves = capture.analysis.segmentation.outer_moves;
  for (std::size_t i = 0; i < moves.size(); ++i) {
    if (std::abs(moves[i].angle_deg) >= min_angle) out.push_back(i);
  }
  return out;
}

std::size_t plotted_turn_rounds(const ReportCapture& capture) {
  return capture.result().gyro_encoder ? estimated_turn_rounds(capture).size()
                                       : raw_turn_rounds(capture).size();
}

std::size_t plotted_flips(const ReportCapture& capture) {
  return capture.result().gyro_accel ? capture.result().gyro_accel->flips.size()
                                     : raw_flips(capture).size();
}

double line_at(const estimation::FitLine& line, double t_ref, double t) noexcept {
  return line.level + line.slope * (t - t_ref);
}

double heading_change_deg(double heading_deg, double ref_deg) noexcept {
  return wrap_180(heading_deg - ref_deg);
}

std::vector<PlotPoint> binned(const std::vector<estimation::NavPoint>& points, double t0, double t1,
                              double t_ref, double scale, int bins, const PointValue& value) {
  std::vector<PlotPoint> out;
  const auto first =
      std::lower_bound(points.begin(), points.end(), t0,
                       [](const estimation::NavPoint& p, double t) { return p.time_s < t; });
  const auto last =
      std::upper_bound(first, points.end(), t1,
                       [](double t, const estimation::NavPoint& p) { return t < p.time_s; });
  if (first == last) return out;
  const double bin_s = std::max((t1 - t0) / std::max(bins, 1), 1e-9);
  double sum_t = 0, sum_y = 0;
  int n = 0;
  double bin_end = first->time_s + bin_s;
  auto flush = [&] {
    if (n > 0) out.push_back({sum_t / n - t_ref, scale * (sum_y / n)});
    sum_t = sum_y = 0;
    n = 0;
  };
  for (auto p = first; p != last; ++p) {
    if (p->time_s >= bin_end) {
      flush();
      bin_end = p->time_s + bin_s;
    }
    sum_t += p->time_s;
    sum_y += value(*p);
    ++n;
  }
  flush();
  return out;
}

}  // namespace hilt::report
