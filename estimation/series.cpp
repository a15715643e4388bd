#include "estimation/series.hpp"

#include <system_error>

#include "rins_io/capture_reader.hpp"

namespace hilt::estimation {
namespace {

constexpr double kDegPerCount = 360.0 / rins_io::kEncoderCountsPerRev;
constexpr std::int64_t kHalfRev = rins_io::kEncoderCountsPerRev / 2;

// Signed encoder change between two readings, counts, taking the shorter way round.
std::int64_t count_delta(std::uint32_t from, std::uint32_t to) noexcept {
  std::int64_t d = static_cast<std::int64_t>(to % rins_io::kEncoderCountsPerRev) -
                   static_cast<std::int64_t>(from % rins_io::kEncoderCountsPerRev);
  if (d >= kHalfRev) d -= rins_io::kEncoderCountsPerRev;
  if (d < -kHalfRev) d += rins_io::kEncoderCountsPerRev;
  return d;
}

}  // namespace

void SeriesBuilder::reserve(std::size_t n) {
  prefaulter_.reset();
  reserve_on_huge_pages(series_.points, n);
  reserve_on_huge_pages(series_.encoders.inner_deg, n);
  reserve_on_huge_pages(series_.encoders.outer_deg, n);
  reserve_on_huge_pages(series_.pitch_deg, n);
  // The kernel zeroes each new page at its first write, about 1 GB/s on this VM: the largest cost
  // of `hilt analyze` on the reading thread. The prefaulter does it on the other core meanwhile
  // (not worth a thread for a series of a few minutes).
  constexpr std::size_t kAhead = 1 << 18;  // points: 13 MB of the arrays at most beyond the filled
  if (n < (1 << 16)) return;
  prefaulter_ = std::make_unique<PagePrefaulter>(
      std::vector<PagePrefaulter::Array>{
          {series_.points.data(), sizeof(NavPoint)},
          {series_.encoders.inner_deg.data(), sizeof(double)},
          {series_.encoders.outer_deg.data(), sizeof(double)},
          {series_.pitch_deg.data(), sizeof(float)},
      },
      series_.points.capacity(), kAhead);
}

void SeriesBuilder::add(const rins_io::NavSample& s) {
  const rins_io::CounterStep step = restarts_.on_counter(static_cast<std::uint32_t>(s.counter));
  if (step == rins_io::CounterStep::kRestart) {
    restarted_ = true;
    series_.breaks.push_back(
        {series_.points.size(), restarts_.restart_before(), restarts_.restart_first()});
  }
  if (restarted_) {
    ++series_.frames.after_restart;
    return;
  }
  if (step == rins_io::CounterStep::kStale) {
    ++series_.frames.out_of_order;
    return;
  }
  if ((s.status & rins_io::kStatusNavValid) == 0) {
    ++series_.frames.nav_invalid;
    return;
  }
  if (series_.points.empty()) {
    inner_unwrapped_ = s.inner_counts % rins_io::kEncoderCountsPerRev;
    outer_unwrapped_ = s.outer_counts % rins_io::kEncoderCountsPerRev;
  } else {
    inner_unwrapped_ += count_delta(inner_counts_, s.inner_counts);
    outer_unwrapped_ += count_delta(outer_counts_, s.outer_counts);
  }
  inner_counts_ = s.inner_counts;
  outer_counts_ = s.outer_counts;
  series_.points.push_back({s.time_s, s.heading_deg, s.vel_east_mps, s.vel_north_mps});
  series_.encoders.inner_deg.push_back(static_cast<double>(inner_unwrapped_) * kDegPerCount);
  series_.encoders.outer_deg.push_back(static_cast<double>(outer_unwrapped_) * kDegPerCount);
  series_.pitch_deg.push_back(static_cast<float>(s.pitch_deg));
  if (prefaulter_) prefaulter_->filled(series_.points.size());
  lat_sum_ += s.lat_deg;
  height_sum_ += s.height_m;
}

CaptureSeries SeriesBuilder::finish(const FrameStats& stats) && {
  prefaulter_.reset();
  const FrameStats mine = series_.frames;
  series_.frames = stats;
  series_.frames.out_of_order = mine.out_of_order;
  series_.frames.nav_invalid = mine.nav_invalid;
  series_.frames.after_restart = mine.after_restart;
  if (!series_.points.empty()) {
    series_.lat_deg = lat_sum_ / static_cast<double>(series_.points.size());
    series_.height_m = height_sum_ / static_cast<double>(series_.points.size());
  }
  return std::move(series_);
}

CaptureSeries series_from_samples(std::span<const rins_io::NavSample> samples) {
  SeriesBuilder builder;
  builder.reserve(samples.size());
  for (const rins_io::NavSample& s : samples) builder.add(s);
  FrameStats stats;
  stats.nav = samples.size();
  for (std::size_t i = 1; i < samples.size(); ++i) {
    if (samples[i].counter != samples[i - 1].counter + 1) ++stats.counter_gaps;
  }
  return std::move(builder).finish(stats);
}

CaptureSeries load_series(const std::filesystem::path& path) {
  struct Handler : rins_io::NavSampleHandler {
    SeriesBuilder builder;
    void on_nav(const rins_io::NavSample& s) override { builder.add(s); }
  };
  Handler handler;
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec) handler.builder.reserve(static_cast<std::size_t>(size / 90 + 16));
  const rins_io::LinkStats link = rins_io::read_capture(path, handler);
  FrameStats stats;
  stats.nav = link.nav;
  stats.other = link.other;
  stats.crc_errors = link.crc_errors;
  stats.bytes_skipped = link.bytes_skipped;
  stats.counter_gaps = link.counter_gaps;
  return std::move(handler.builder).finish(stats);
}

}  // namespace hilt::estimation
