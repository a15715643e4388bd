#pragma once
// The one pump of a unit's byte stream (docs/architecture.md, "The one byte path"): it reads a
// Link, or is handed the bytes of an in-process source, and gives each consumer the stream in
// order: the bytes exactly as received and the typed events at their byte offsets to every
// ByteSink (a capture file and its sidecar, the run's unit session), and the frames of the one
// stream parser to every FrameHandler. `hilt capture`, a run on hardware and a run on the
// in-process simulated rig all take the unit's stream from it.
//
// The events are the link's own (a line lost and back, the Modbus unit's FIFO overflow, counter
// jump and restart), each between the bytes before and after its offset, and the unit restarts
// the pump decides itself (UnitRestartRule: the link's word or the NAV counters, once per
// restart), after the bytes of the piece of stream whose frames showed it, at that piece's start.
//
// Each consumer sees each piece of the stream even when another one throws (a full disk, the run
// stopping at a lost line); the first exception is rethrown once all have seen it.
#include <chrono>
#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <vector>

#include "rins_io/byte_sink.hpp"
#include "rins_io/link.hpp"
#include "rins_io/stream_parser.hpp"
#include "rins_io/unit_restart.hpp"

namespace hilt::rins_io {

class LinkPump final : private FrameHandler {
 public:
  // Reads `link` at poll(); without a link the stream comes through deliver().
  explicit LinkPump(Link* link = nullptr);
  // The common case: one frame handler and an optional raw sink (the capture file) on `link`.
  LinkPump(Link& link, FrameHandler& frames, ByteSink* raw = nullptr);
  LinkPump(const LinkPump&) = delete;
  LinkPump& operator=(const LinkPump&) = delete;

  // Consumers are served in the order they were added; a removed one sees nothing more.
  void add_sink(ByteSink& sink);
  void remove_sink(ByteSink& sink) noexcept;
  void add_frames(FrameHandler& frames);
  void remove_frames(FrameHandler& frames) noexcept;

  // One read of the link of at most `timeout`, handed on with the link's new events; returns the
  // bytes received (0 on timeout). Throws LinkError when the link is lost, and what a consumer
  // throws.
  std::size_t poll(std::chrono::milliseconds timeout);
  // Bytes of an in-process source (the simulated world), received at `at`, with what the source
  // noticed (byte offsets in this pump's stream).
  void deliver(std::span<const std::uint8_t> bytes,
               SteadyTime at = std::chrono::steady_clock::now(),
               std::vector<LinkEvent> events = {});
  // End of the stream: an incomplete frame at the end counts as skipped bytes.
  void finish() noexcept { parser_.finish(); }

  // The parser's counters of the whole stream.
  const LinkStats& stats() const noexcept { return parser_.stats(); }
  // Bytes handed to the sinks so far: the offset of the next byte.
  std::uint64_t offset() const noexcept { return offset_; }
  // Reception time of the bytes being handed on (valid inside a consumer) or last received.
  SteadyTime last_received_at() const noexcept { return received_at_; }
  // What the link counts itself (Link::counters()); empty without a link.
  LinkCounters link_counters() const;
  Link* link() noexcept { return link_; }

 private:
  void on_frame(const RawFrame& frame) override;
  void piece(std::span<const std::uint8_t> bytes);
  void emit(const LinkEvent& event);
  template <class Call>
  void to_sinks(Call call);

  Link* link_;
  StreamParser parser_;
  UnitRestartRule restarts_;
  std::vector<ByteSink*> sinks_;
  std::vector<FrameHandler*> frames_;
  std::deque<LinkEvent> pending_;     // the link's events beyond the bytes handed on so far
  std::optional<LinkEvent> decided_;  // a restart the counters of the piece being parsed showed
  std::uint64_t offset_ = 0, piece_start_ = 0;
  SteadyTime received_at_{};
  std::vector<std::uint8_t> buffer_;
};

}  // namespace hilt::rins_io
