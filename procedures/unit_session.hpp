#pragma once
// The run's side of the unit link: every byte the unit sends goes through the one stream parser
// (so what CI tests is what runs in the lab) and, while a capture phase is open, into its capture
// file. Keeps the live statistics, the newest NAV sample and the ACKs, and sends commands with ACK,
// timeout and retries.
//
// Faults of the unit's side it stops the run for (hilt::Error from on_bytes/on_link_event, so from
// the rig's clock; docs/turntable.md "Fault drills", drills 9 and 10):
//  - the link lost while a capture is open: that capture has lost data (outside a capture the
//    link re-opens or reconnects on its own and the run carries on);
//  - the unit restarted (rins::CounterContinuity): its navigation, compensation and scheme
//    began again, so nothing measured across it holds.
// Both are recorded in the open capture's sidecar as link_events at their byte offsets.
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "procedures/rig.hpp"
#include "rins_io/capture_writer.hpp"
#include "rins_io/counter_continuity.hpp"
#include "rins_io/link.hpp"
#include "rins_io/messages.hpp"
#include "rins_io/nav_sample.hpp"
#include "rins_io/stream_parser.hpp"

namespace hilt::procedures {

// Frame statistics of a span of the stream (a capture phase), for the data-quality limits.
struct PhaseStats {
  std::uint64_t nav = 0;
  std::uint64_t crc_errors = 0;
  std::uint64_t counter_gaps = 0;
  // Of the current stream: a unit restart the link reports (the Modbus unit link) starts a new
  // one, whose counters have nothing to do with the old ones.
  std::int64_t first_counter = -1, last_counter = -1;
  std::uint64_t earlier_streams_expected = 0;  // counter spans of the streams before
  std::uint64_t streams = 0;                   // streams with NAV frames in the phase
  // NAV frames missing from the counter sequence between the first and the last frame of each
  // stream, percent.
  double frame_loss_pct() const noexcept;
  // CRC failures per candidate frame (valid NAV + failed), percent.
  double crc_error_pct() const noexcept;
};

struct CommandOptions {
  double ack_timeout_s = 1.0;  // clock time per try
  int tries = 3;
};

class UnitSession final : public ByteSink, private rins::FrameHandler {
 public:
  UnitSession(Rig& rig, CommandOptions options = {});
  ~UnitSession() override;
  UnitSession(const UnitSession&) = delete;
  UnitSession& operator=(const UnitSession&) = delete;

  void on_bytes(std::span<const std::uint8_t> bytes) override;
  void on_link_event(const rins::LinkEvent& event) override;

  // Sends the command and waits for its ACK (clock time), retrying; throws hilt::Error naming the
  // command and the ACK's reason, or the missing ACK. `poll` runs between polls (abort checks).
  void command(const rins::Command& command, const std::function<void()>& poll = {});
  // Sends a command without waiting for the ACK (STOP on the abort path). Never throws.
  void send_no_wait(const rins::Command& command) noexcept;

  // Opens a capture phase: bytes from now on go to `path` too (rins_io's capture writer: the bytes
  // as received, fsynced at least once a second, a JSON sidecar); phase statistics restart.
  // The link's own counters (LinkReport, the Modbus unit link) go into the sidecar as the
  // phase's "link_stats" and "link_events" (counted from the capture's start, byte offsets in the
  // capture file), as in `hilt capture`'s sidecar.
  void open_capture(const std::filesystem::path& path);
  // Closes the capture (fsync, complete sidecar with `end_reason`); returns its path, or nothing
  // if none was open.
  std::optional<std::filesystem::path> close_capture(const std::string& end_reason = "complete");
  bool capturing() const noexcept { return capture_ != nullptr; }
  // Writes out what the open capture holds and fsyncs it (the data so far, for an interim
  // estimate); returns its path. Throws hilt::Error when no capture is open.
  std::filesystem::path sync_capture();

  const rins::LinkStats& link_stats() const noexcept { return parser_.stats(); }
  const PhaseStats& phase_stats() const noexcept { return phase_; }
  std::uint64_t nav_frames() const noexcept { return parser_.stats().nav; }
  // Newest valid NAV sample, if any has arrived.
  const std::optional<rins::NavSample>& latest() const noexcept { return latest_; }
  // Clock time at which the last NAV frame arrived.
  double last_nav_clock_s() const noexcept { return last_nav_clock_s_; }
  // What the link noticed (unit restarts, FIFO overflow, counter jumps) since the last call, for
  // the run's messages; byte offsets in the stream since the session began.
  std::vector<rins::LinkEvent> take_link_events();

  // Collects NAV samples until `frames` more have arrived (for attitude averaging); stop() returns
  // them.
  void start_collecting() {
    collected_.clear();
    collecting_ = true;
  }
  std::vector<rins::NavSample> stop_collecting();

 private:
  void on_frame(const rins::RawFrame& frame) override;
  // Adds an event to the open capture's sidecar at `byte_offset` of the capture.
  void note_in_capture(std::uint64_t byte_offset, const std::string& kind,
                       const std::string& detail);
  void set_capture_report(const rins::LinkReport& link_now);
  std::string unit_time_text() const;
  void feed(std::span<const std::uint8_t> bytes);
  void new_stream();
  rins::LinkStats phase_frame_stats() const;
  rins::LinkReport phase_link_report(const rins::LinkReport& now) const;

  Rig& rig_;
  CommandOptions options_;
  rins::StreamParser parser_;
  rins::CounterUnwrapper unwrapper_;
  rins::CounterContinuity continuity_;
  std::string fault_;              // set by on_frame (the parser cannot throw), thrown by on_bytes
  std::uint64_t chunk_start_ = 0;  // capture bytes before the chunk being parsed
  rins::LinkReport capture_events_;  // the session's own events of the open capture
  rins::LinkReport last_link_;       // the link's report as last read
  bool link_saw_restart_ = false;    // the link reported the restart the counters show
  std::unique_ptr<rins::CaptureWriter> capture_;
  PhaseStats phase_;
  rins::LinkStats phase_start_stats_;
  rins::LinkReport phase_start_link_;
  std::size_t link_events_seen_ = 0;          // of the link's events, placed in the stream
  std::size_t link_events_taken_ = 0;         // ... and handed to take_link_events()
  std::vector<rins::LinkEvent> link_events_;  // all the link's events so far
  double link_report_clock_s_ = -1e300;       // when the capture's link report was last set
  std::optional<rins::NavSample> latest_;
  double last_nav_clock_s_ = 0;
  std::array<std::optional<rins::AckResult>, 256> acks_{};
  bool collecting_ = false;
  std::vector<rins::NavSample> collected_;
};

}  // namespace hilt::procedures
