#pragma once
// Incremental frame parser for ICD RINS-SER-1 byte streams: bytes arrive in chunks of any size, a
// frame may be split at any byte. Resynchronises after garbage, truncated frames and CRC errors;
// never throws on bad bytes; no allocation per byte or per frame (one fixed buffer).
#include <array>
#include <cstdint>
#include <span>

#include "rins_io/messages.hpp"

namespace hilt::rins_io {

// Counters with fixed meanings (tests and tools rely on them; see docs/rins-link.md):
struct LinkStats {
  std::uint64_t nav = 0;            // NAV frames with a valid CRC (and the ICD's 84-byte payload)
  std::uint64_t other = 0;          // valid frames of any other id (including unknown ids)
  std::uint64_t crc_errors = 0;     // candidate frames (sync and length seen) whose CRC failed
  std::uint64_t bytes_skipped = 0;  // input bytes that belong to no valid frame
  std::uint64_t counter_gaps = 0;   // valid NAV frames whose counter != previous + 1 (mod 2^32)
  std::uint64_t bytes = 0;          // all input bytes
  bool operator==(const LinkStats&) const = default;
};

// One valid frame; the payload view is valid only during the callback.
struct RawFrame {
  std::uint8_t id;
  std::span<const std::uint8_t> payload;
};

class FrameHandler {
 public:
  virtual ~FrameHandler() = default;
  virtual void on_frame(const RawFrame& frame) = 0;
};

class StreamParser {
 public:
  explicit StreamParser(FrameHandler& handler) noexcept : handler_(handler) {}

  // Parses what it can; keeps an incomplete candidate for the next call.
  void feed(std::span<const std::uint8_t> bytes) noexcept;
  // End of stream: the bytes of an incomplete candidate belong to no valid frame.
  void finish() noexcept;

  const LinkStats& stats() const noexcept { return stats_; }

 private:
  // Parses buffer_[0, size_); returns how many bytes were consumed.
  std::size_t parse(const std::uint8_t* data, std::size_t size) noexcept;
  void deliver(const std::uint8_t* frame) noexcept;

  FrameHandler& handler_;
  LinkStats stats_;
  bool have_counter_ = false;
  std::uint32_t last_counter_ = 0;
  // Room for an incomplete candidate plus one more chunk of input.
  static constexpr std::size_t kChunk = 1 << 16;
  std::array<std::uint8_t, kMaxFrameBytes + kChunk> buffer_{};
  std::size_t buffered_ = 0;
};

}  // namespace hilt::rins_io
