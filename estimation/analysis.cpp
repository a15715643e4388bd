#include "estimation/analysis.hpp"

#include <future>
#include <utility>

#include "core/error.hpp"

namespace hilt::estimation {
namespace {

void check_input(const CaptureSeries& series, const AnalysisOptions& options) {
  if (const std::string bad = options.validate(); !bad.empty()) {
    throw InputError("invalid analysis options: " + bad);
  }
  refuse_stream_breaks(series.breaks, "the capture");
  if (series.points.empty()) throw InputError("no NAV frames");
}

AnalysisResult estimate(const CaptureSeries& series, const Segmentation& seg,
                        const AnalysisOptions& options) {
  AnalysisResult result;
  result.frames = series.frames;
  result.lat_deg = series.lat_deg;
  result.height_m = series.height_m;
  SegmentSummary& sum = result.segments;
  sum.duration_s = series.points.back().time_s - series.points.front().time_s;
  sum.inner_runs = static_cast<int>(seg.inner_runs.size());
  sum.passes = static_cast<int>(seg.passes.size());
  sum.outer_moves = static_cast<int>(seg.outer_moves.size());
  for (const InnerTransition& t : seg.transitions) {
    if (t.kind == TransitionKind::kTurnRound) ++sum.turnrounds;
    if (t.kind == TransitionKind::kStart) ++sum.starts;
    if (t.kind == TransitionKind::kStop) ++sum.stops;
  }
  // The two estimators only read the series and its segmentation: the gyro-accelerometer one runs
  // on a second thread while the gyro-encoder one runs here (same results, both cores busy).
  auto gyro_accel = std::async(std::launch::async, [&] {
    return estimate_gyro_accel(series, seg, options.gyro_accel, result.gyro_accel_reason);
  });
  result.gyro_encoder =
      estimate_gyro_encoder(series, seg, options.gyro_encoder, result.gyro_encoder_reason);
  result.gyro_accel = gyro_accel.get();
  return result;
}

}  // namespace

std::string AnalysisOptions::validate() const {
  if (auto m = segmentation.validate(); !m.empty()) return "segmentation." + m;
  if (auto m = gyro_encoder.validate(); !m.empty()) return "gyro_encoder." + m;
  if (auto m = gyro_accel.validate(); !m.empty()) return "gyro_accel." + m;
  return {};
}

AnalysisResult analyze_series(const CaptureSeries& series, const AnalysisOptions& options) {
  check_input(series, options);
  return estimate(series, segment(series, options.segmentation), options);
}

AnalysisResult analyze_samples(std::span<const rins_io::NavSample> samples,
                               const AnalysisOptions& options) {
  return analyze_series(series_from_samples(samples), options);
}

AnalysisResult analyze_capture(const std::filesystem::path& path, const AnalysisOptions& options) {
  return analyze_capture_in_full(path, options).result;
}

CaptureAnalysis analyze_capture_in_full(const std::filesystem::path& path,
                                        const AnalysisOptions& options) {
  CaptureSeries series = load_series(path);
  refuse_stream_breaks(series.breaks, path.string());
  if (series.points.empty()) throw InputError(path.string() + ": no NAV frames in the capture");
  return analyze_series_in_full(std::move(series), options);
}

CaptureAnalysis analyze_series_in_full(CaptureSeries series, const AnalysisOptions& options) {
  check_input(series, options);
  CaptureAnalysis analysis;
  analysis.series = std::move(series);
  analysis.segmentation = segment(analysis.series, options.segmentation);
  analysis.result = estimate(analysis.series, analysis.segmentation, options);
  return analysis;
}

void AnalysedCaptures::keep(const std::filesystem::path& path, CaptureAnalysis analysis) {
  by_path_.insert_or_assign(std::filesystem::weakly_canonical(path), std::move(analysis));
}

std::optional<CaptureAnalysis> AnalysedCaptures::take(const std::filesystem::path& path) {
  const auto it = by_path_.find(std::filesystem::weakly_canonical(path));
  if (it == by_path_.end()) return std::nullopt;
  std::optional<CaptureAnalysis> analysis(std::move(it->second));
  by_path_.erase(it);
  return analysis;
}

}  // namespace hilt::estimation
