#pragma once
// The whole analysis of one capture: segmentation, gyro-encoder and gyro-accelerometer estimators.
// `hilt analyze` and `hilt run` call these; they need nothing but the NAV data, so any capture can
// be analysed alone.
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <string>

#include "estimation/gyro_accel.hpp"
#include "estimation/gyro_encoder.hpp"
#include "estimation/result.hpp"
#include "estimation/segmentation.hpp"

namespace hilt::estimation {

struct AnalysisOptions {
  SegmentationOptions segmentation;
  GyroEncoderOptions gyro_encoder;
  GyroAccelOptions gyro_accel;
  // Empty when valid, otherwise "<block>.<field> ...".
  std::string validate() const;
};

// Throws hilt::InputError for invalid options and when the series holds no NAV frame.
AnalysisResult analyze_series(const CaptureSeries& series, const AnalysisOptions& options = {});
AnalysisResult analyze_samples(std::span<const rins_io::NavSample> samples,
                               const AnalysisOptions& options = {});
// Reads the capture in one streaming pass; throws hilt::Error when it cannot be read and
// hilt::InputError naming the file when it holds no NAV frame.
AnalysisResult analyze_capture(const std::filesystem::path& path,
                               const AnalysisOptions& options = {});

// One parse of a capture kept whole: the series, its segmentation and the estimators' result, for
// a caller that draws what the estimators measured (the run report) without parsing twice.
struct CaptureAnalysis {
  CaptureSeries series;
  Segmentation segmentation;
  AnalysisResult result;
};

// As analyze_series (same result, same errors), keeping the series and its segmentation.
CaptureAnalysis analyze_series_in_full(CaptureSeries series, const AnalysisOptions& options = {});
// As analyze_capture (same result, same errors), keeping the series and its segmentation.
CaptureAnalysis analyze_capture_in_full(const std::filesystem::path& path,
                                        const AnalysisOptions& options = {});

// Analyses of capture files made earlier in this process, by path, for a later reader of the same
// file: a run's report takes its estimate steps' analyses instead of reading the files again (a
// 2 h capture is 130 MB to parse and 90 MB of series to build).
class AnalysedCaptures {
 public:
  // Replaces what was kept for `path` (an interim analysis of a capture still being written).
  void keep(const std::filesystem::path& path, CaptureAnalysis analysis);
  // The analysis kept for `path`, handed over (nothing is kept for it afterwards).
  std::optional<CaptureAnalysis> take(const std::filesystem::path& path);

 private:
  std::map<std::filesystem::path, CaptureAnalysis> by_path_;
};

}  // namespace hilt::estimation
