#pragma once
// The compact time series the estimators work on: only the NAV channels they read, 52 bytes a frame
// (a full NavSample has 136), so a 2 h capture (1.45 M frames) takes 76 MB. The encoder angles are
// unwrapped as the series is built: no second pass over it, and no raw counts kept.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <vector>

#include "estimation/huge_pages.hpp"
#include "estimation/stream_breaks.hpp"
#include "rins_io/nav_sample.hpp"
#include "rins_io/unit_restart.hpp"

namespace hilt::estimation {

// What every estimator and the report read of a frame (32 bytes, no padding).
struct NavPoint {
  double time_s = 0;  // unwrapped counter / 200 Hz: robust to dropped frames and counter wrap
  double heading_deg = 0;
  double vel_east_mps = 0, vel_north_mps = 0;
};

// Encoder angles unwrapped across 0/360, degrees, one per NavPoint.
struct EncoderTracks {
  std::vector<double> inner_deg, outer_deg;
};

// Stream statistics of the capture, as the parser counted them.
struct FrameStats {
  std::uint64_t nav = 0, other = 0, crc_errors = 0, bytes_skipped = 0, counter_gaps = 0;
  std::uint64_t out_of_order = 0;   // NAV frames dropped here because their counter did not advance
  std::uint64_t nav_invalid = 0;    // NAV frames dropped here: status bit 0 (navigation valid) off
  std::uint64_t after_restart = 0;  // NAV frames after a unit restart, not in the series
};

struct CaptureSeries {
  std::vector<NavPoint> points;  // strictly increasing time
  EncoderTracks encoders;        // one angle of each axis per point
  std::vector<float> pitch_deg;  // one per point (only the flips' step direction reads it)
  FrameStats frames;
  double lat_deg = 0, height_m = 0;  // mean over the capture (site of the local gravity)
  std::vector<StreamBreak> breaks;   // unit restarts; the series ends at the first
};

// Builds the series from decoded samples; frames whose counter does not advance are dropped and
// counted (a corrupted counter that passed the CRC must not fold time back), and so are NAV-invalid
// frames; a unit restart (rins_io::UnitRestartRule, the pump's rule, from the counters: a file
// holds bytes only) ends the series and is recorded in `breaks`. Each encoder reading is unwrapped
// from the previous point's by the shorter way round.
class SeriesBuilder {
 public:
  // Room for n points, on huge pages faulted in ahead of add() on a helper thread.
  void reserve(std::size_t n);
  void add(const rins_io::NavSample& sample);
  CaptureSeries finish(const FrameStats& stats) &&;

 private:
  CaptureSeries series_;
  rins_io::UnitRestartRule restarts_;
  bool restarted_ = false;
  double lat_sum_ = 0, height_sum_ = 0;
  std::uint32_t inner_counts_ = 0, outer_counts_ = 0;  // of the last point
  std::int64_t inner_unwrapped_ = 0, outer_unwrapped_ = 0;
  std::unique_ptr<PagePrefaulter> prefaulter_;
};

CaptureSeries series_from_samples(std::span<const rins_io::NavSample> samples);
// Reads a capture file in one streaming pass (no full NavSample vector). Throws hilt::Error naming
// the file when it cannot be read.
CaptureSeries load_series(const std::filesystem::path& path);

}  // namespace hilt::estimation
