#pragma once
// One capture phase of a run: the unit's stream from the phase's start into a capture file
// (rins_io's CaptureWriter: the bytes as received, fsynced at least once a second, a JSON
// sidecar), with the phase's frame statistics for the data-quality limits. While open it is a
// consumer of the rig's LinkPump: the link's events go into the sidecar at their byte offsets in
// this file, and the link's own counters as counted since the phase began (docs/rins-link.md,
// "hilt run's captures").
#include <cstdint>
#include <filesystem>
#include <string>

#include "core/clock.hpp"
#include "core/file_digest.hpp"
#include "rins_io/capture_writer.hpp"
#include "rins_io/link_pump.hpp"

namespace hilt::procedures {

// Frame statistics of a span of the stream (a capture phase), for the data-quality limits.
struct PhaseStats {
  std::uint64_t nav = 0;
  std::uint64_t crc_errors = 0;
  std::uint64_t counter_gaps = 0;
  // Of the current stream: a unit restart or counter jump starts a new one, whose counters have
  // nothing to do with the old ones.
  std::int64_t first_counter = -1, last_counter = -1;
  std::uint64_t earlier_streams_expected = 0;  // counter spans of the streams before
  std::uint64_t streams = 0;                   // streams with NAV frames in the phase
  // NAV frames missing from the counter sequence between the first and the last frame of each
  // stream, percent.
  double frame_loss_pct() const noexcept;
  // CRC failures per candidate frame (valid NAV + failed), percent.
  double crc_error_pct() const noexcept;
};

class CapturePhase final : public rins_io::ByteSink {
 public:
  // Creates the file (and its directory) and joins `stream` from its next byte. `link` is the
  // unit's link spec, for the sidecar.
  CapturePhase(const std::filesystem::path& path, const std::string& link,
               rins_io::LinkPump& stream, Clock& clock);
  ~CapturePhase() override;  // leaves the stream; an unclosed file ends "aborted"
  CapturePhase(const CapturePhase&) = delete;
  CapturePhase& operator=(const CapturePhase&) = delete;

  void on_bytes(std::span<const std::uint8_t> bytes) override;
  void on_link_event(const rins_io::LinkEvent& event) override;
  // A NAV frame of the phase (its counter unwrapped), counted for the frame loss.
  void count_nav(std::int64_t counter) noexcept;

  // Writes out what the file holds and fsyncs it (an interim estimate reads it).
  void sync() { writer_.sync(); }
  // Leaves the stream, closes the file (complete sidecar with `end_reason`); its size and sha256
  // as written.
  FileDigest close(const std::string& end_reason);

  PhaseStats stats() const noexcept;
  const std::filesystem::path& path() const noexcept { return writer_.path(); }

 private:
  void refresh_sidecar();
  rins_io::LinkStats frame_stats() const noexcept;

  rins_io::LinkPump& stream_;
  Clock& clock_;
  rins_io::CaptureWriter writer_;
  PhaseStats stats_;
  rins_io::LinkStats start_stats_;
  rins_io::LinkCounters start_counters_;
  std::uint64_t start_offset_;
  double sidecar_clock_s_ = -1e300;  // when the sidecar's statistics were last set
  bool joined_ = true;
};

}  // namespace hilt::procedures
