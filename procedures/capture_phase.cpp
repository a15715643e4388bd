#include "procedures/capture_phase.hpp"

#include <algorithm>
#include <system_error>

#include "core/error.hpp"

namespace hilt::procedures {
namespace {

const std::filesystem::path& with_directory(const std::filesystem::path& path) {
  std::error_code ec;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  if (ec)
    throw hilt::Error("cannot create directory " + path.parent_path().string() + ": " +
                      ec.message());
  return path;
}

}  // namespace

double PhaseStats::frame_loss_pct() const noexcept {
  std::uint64_t expected = earlier_streams_expected;
  if (first_counter >= 0 && last_counter >= first_counter)
    expected += static_cast<std::uint64_t>(last_counter - first_counter + 1);
  if (expected == 0) return 0;
  const double lost = static_cast<double>(expected) - static_cast<double>(nav);
  return lost > 0 ? 100.0 * lost / static_cast<double>(expected) : 0.0;
}

double PhaseStats::crc_error_pct() const noexcept {
  const double candidates = static_cast<double>(nav + crc_errors);
  return candidates > 0 ? 100.0 * static_cast<double>(crc_errors) / candidates : 0.0;
}

CapturePhase::CapturePhase(const std::filesystem::path& path, const std::string& link,
                           rins_io::LinkPump& stream, Clock& clock)
    : stream_(stream),
      clock_(clock),
      writer_(with_directory(path), link),
      start_stats_(stream.stats()),
      start_counters_(stream.link_counters()),
      start_offset_(stream.offset()) {
  writer_.set_link_counters(rins_io::counted_since(start_counters_, start_counters_));
  stream_.add_sink(*this);
}

CapturePhase::~CapturePhase() {
  if (joined_) stream_.remove_sink(*this);
}

void CapturePhase::on_bytes(std::span<const std::uint8_t> bytes) {
  writer_.write(bytes);
  // The link's counters are a copy: taken for the sidecar a few times a second (it is written
  // once a second).
  constexpr double kSidecarPeriodS = 0.25;
  const double now = clock_.now_s();
  if (now - sidecar_clock_s_ >= kSidecarPeriodS) {
    refresh_sidecar();
    sidecar_clock_s_ = now;
  }
  writer_.tick();
}

void CapturePhase::on_link_event(const rins_io::LinkEvent& event) {
  rins_io::LinkEvent here = event;
  here.byte_offset -= std::min(event.byte_offset, start_offset_);
  writer_.on_link_event(here);
  if (event.kind != rins_io::LinkEventKind::kUnitRestart &&
      event.kind != rins_io::LinkEventKind::kCounterJump)
    return;
  // A new stream: the counters before and after are two sequences.
  if (stats_.first_counter >= 0 && stats_.last_counter >= stats_.first_counter)
    stats_.earlier_streams_expected +=
        static_cast<std::uint64_t>(stats_.last_counter - stats_.first_counter + 1);
  stats_.first_counter = stats_.last_counter = -1;
}

void CapturePhase::count_nav(std::int64_t counter) noexcept {
  ++stats_.nav;
  if (stats_.first_counter < 0) {
    stats_.first_counter = counter;
    ++stats_.streams;
  }
  stats_.last_counter = counter;
}

rins_io::LinkStats CapturePhase::frame_stats() const noexcept {
  rins_io::LinkStats stats = stream_.stats();
  stats.nav -= start_stats_.nav;
  stats.other -= start_stats_.other;
  stats.crc_errors -= start_stats_.crc_errors;
  stats.bytes_skipped -= start_stats_.bytes_skipped;
  stats.counter_gaps -= start_stats_.counter_gaps;
  stats.bytes -= start_stats_.bytes;
  return stats;
}

PhaseStats CapturePhase::stats() const noexcept {
  PhaseStats s = stats_;
  const rins_io::LinkStats frames = frame_stats();
  s.crc_errors = frames.crc_errors;
  s.counter_gaps = frames.counter_gaps;
  return s;
}

void CapturePhase::refresh_sidecar() {
  writer_.set_stats(frame_stats());
  writer_.set_link_counters(rins_io::counted_since(start_counters_, stream_.link_counters()));
}

FileDigest CapturePhase::close(const std::string& end_reason) {
  if (joined_) stream_.remove_sink(*this);
  joined_ = false;
  refresh_sidecar();
  return writer_.close(end_reason);
}

}  // namespace hilt::procedures
