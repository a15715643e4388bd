#pragma once
// Pumps a Link through the one stream parser: every received byte goes first to an optional raw
// sink (the capture file), then through the parser to a FrameHandler.
#include <array>
#include <chrono>
#include <cstdint>
#include <span>

#include "rins_io/byte_sink.hpp"
#include "rins_io/link.hpp"
#include "rins_io/stream_parser.hpp"

namespace hilt::rins {

class LinkReceiver {
 public:
  // `raw` sees every received byte, exactly as received, before parsing (its reception time is
  // last_received_at()). `frames` is called from inside poll() and must not throw (the parser is
  // noexcept).
  LinkReceiver(Link& link, FrameHandler& frames, ByteSink* raw = nullptr) noexcept
      : link_(link), raw_(raw), parser_(frames) {}

  // One read of at most `timeout`; returns the bytes received (0 on timeout). Throws LinkError
  // when the link is lost (and whatever the raw sink throws, e.g. a full disk).
  std::size_t poll(std::chrono::milliseconds timeout);
  // End of the stream: an incomplete frame at the end counts as skipped bytes.
  void finish() noexcept { parser_.finish(); }

  const LinkStats& stats() const noexcept { return parser_.stats(); }
  // Reception time of the bytes being parsed (valid inside the FrameHandler) or last received.
  SteadyTime last_received_at() const noexcept { return last_received_at_; }
  Link& link() noexcept { return link_; }

 private:
  Link& link_;
  ByteSink* raw_;
  StreamParser parser_;
  SteadyTime last_received_at_{};
  std::array<std::uint8_t, 16384> buffer_{};
};

}  // namespace hilt::rins
