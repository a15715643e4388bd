#pragma once
// The run's side of the unit: a consumer of the rig's LinkPump (the one stream parser, docs/
// architecture.md "The one byte path") that keeps the newest NAV sample, sends the rig's typed
// commands with timeout and retries, and opens and closes the capture phases (CapturePhase: the
// bytes from then on into a capture file and its sidecar).
//
// Faults of the unit's side it stops the run for (hilt::Error from the pump, so from the rig's
// clock; docs/turntable.md "Fault drills", drills 9 and 10):
//  - the link lost while a capture is open: that capture has lost data (outside a capture the
//    link re-opens or reconnects on its own and the run carries on);
//  - the unit restarted (the pump's unit_restart event: the link's boot id or the counters): its
//    navigation, compensation and scheme began again, so nothing measured across it holds.
// Both are in the open capture's sidecar as link_events at their byte offsets.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "core/file_digest.hpp"
#include "procedures/capture_phase.hpp"
#include "procedures/rig.hpp"
#include "rins_io/link.hpp"
#include "rins_io/messages.hpp"
#include "rins_io/nav_sample.hpp"
#include "rins_io/stream_parser.hpp"

namespace hilt::procedures {

// The unit link lost (no NAV frame for the link timeout, or lost while a capture is open) and the
// unit restarted: the two ends of an attempt a step's retry policy may name (RetryPolicy).
class UnitLinkLost : public hilt::Error {
 public:
  using hilt::Error::Error;
};
class UnitRestarted : public hilt::Error {
 public:
  using hilt::Error::Error;
};

struct CommandOptions {
  double ack_timeout_s = 1.0;  // clock time per try
  int tries = 3;
};

// A capture phase's file once closed: its size and sha256 as written.
struct ClosedCapture {
  std::filesystem::path path;
  FileDigest digest;
};

class UnitSession final : public rins_io::ByteSink, private rins_io::FrameHandler {
 public:
  UnitSession(Rig& rig, CommandOptions options = {});
  ~UnitSession() override;
  UnitSession(const UnitSession&) = delete;
  UnitSession& operator=(const UnitSession&) = delete;

  // The bytes go to the capture phase (its own sink of the pump); the session reads frames.
  void on_bytes(std::span<const std::uint8_t>) override {}
  // Throws hilt::Error for the faults above.
  void on_link_event(const rins_io::LinkEvent& event) override;

  // Sends the command and waits for the unit's reply (clock time), retrying; throws hilt::Error
  // naming the command and the reply's reason, or the missing reply. `poll` runs between polls
  // (abort checks).
  void command(const rins_io::Command& command, const std::function<void()>& poll = {});
  // Sends a command without waiting for the ACK (STOP on the abort path). Never throws.
  void send_no_wait(const rins_io::Command& command) noexcept;

  // Opens a capture phase: bytes from now on go to `path` too; phase statistics restart.
  void open_capture(const std::filesystem::path& path);
  // Closes the capture (fsync, complete sidecar with `end_reason`); returns its path, size and
  // sha256, or nothing if none was open.
  std::optional<ClosedCapture> close_capture(const std::string& end_reason = "complete");
  bool capturing() const noexcept { return capture_ != nullptr; }
  // Writes out what the open capture holds and fsyncs it (the data so far, for an interim
  // estimate); returns its path. Throws hilt::Error when no capture is open.
  std::filesystem::path sync_capture();

  const rins_io::LinkStats& link_stats() const noexcept { return rig_.unit_stream().stats(); }
  // Of the open capture phase, or of the last one closed.
  PhaseStats phase_stats() const noexcept { return capture_ ? capture_->stats() : last_phase_; }
  std::uint64_t nav_frames() const noexcept { return link_stats().nav; }
  // Newest valid NAV sample, if any has arrived.
  const std::optional<rins_io::NavSample>& latest() const noexcept { return latest_; }
  // Clock time at which the last NAV frame arrived.
  double last_nav_clock_s() const noexcept { return last_nav_clock_s_; }
  // The stream's events (the link's and the pump's: unit restarts, FIFO overflow, counter jumps,
  // a line lost and back; not the commands) since the last call, for the run's messages; byte
  // offsets in the unit's stream.
  std::vector<rins_io::LinkEvent> take_link_events() { return std::exchange(events_, {}); }

  // Collects NAV samples until stop_collecting(), which returns them (attitude averaging).
  void start_collecting() {
    collected_.clear();
    collecting_ = true;
  }
  std::vector<rins_io::NavSample> stop_collecting();

 private:
  void on_frame(const rins_io::RawFrame& frame) override;
  std::string unit_time_text() const;

  Rig& rig_;
  CommandOptions options_;
  rins_io::CounterUnwrapper unwrapper_;
  std::unique_ptr<CapturePhase> capture_;
  PhaseStats last_phase_;
  std::vector<rins_io::LinkEvent> events_;  // not yet taken
  std::optional<rins_io::NavSample> latest_;
  double last_nav_clock_s_ = 0;
  bool collecting_ = false;
  std::vector<rins_io::NavSample> collected_;
};

}  // namespace hilt::procedures
