#include "rins_io/stream_parser.hpp"

#include <algorithm>
#include <cstring>

#include "rins_io/byte_order.hpp"
#include "rins_io/codec.hpp"

namespace hilt::rins_io {

void StreamParser::deliver(const std::uint8_t* frame) noexcept {
  const std::uint8_t id = frame[2];
  const std::uint8_t length = frame[3];
  if (id == static_cast<std::uint8_t>(MessageId::kNav) && length == kNavPayloadBytes) {
    ++stats_.nav;
    const auto counter = get_le<std::uint32_t>(frame + 4);
    if (have_counter_ && counter != static_cast<std::uint32_t>(last_counter_ + 1)) {
      ++stats_.counter_gaps;
    }
    have_counter_ = true;
    last_counter_ = counter;
  } else {
    ++stats_.other;
  }
  handler_.on_frame(RawFrame{id, std::span(frame + 4, length)});
}

std::size_t StreamParser::parse(const std::uint8_t* data, std::size_t size) noexcept {
  std::size_t pos = 0;
  while (pos < size) {
    // Look for the first sync byte; everything before it belongs to no frame.
    const auto* sync =
        static_cast<const std::uint8_t*>(std::memchr(data + pos, kSync0, size - pos));
    if (sync == nullptr) {
      stats_.bytes_skipped += size - pos;
      return size;
    }
    const std::size_t at = static_cast<std::size_t>(sync - data);
    stats_.bytes_skipped += at - pos;
    pos = at;
    if (size - pos < kHeaderBytes) {
      // Could still become a frame; a second byte that is not 0x55 rules it out now.
      if (size - pos >= 2 && data[pos + 1] != kSync1) {
        ++stats_.bytes_skipped;
        ++pos;
        continue;
      }
      return pos;
    }
    if (data[pos + 1] != kSync1) {
      ++stats_.bytes_skipped;
      ++pos;
      continue;
    }
    const std::size_t length = data[pos + 3];
    const std::size_t total = kHeaderBytes + length + kCrcBytes;
    if (size - pos < total) return pos;
    const std::uint16_t crc = crc16_ccitt_false(std::span(data + pos + 2, 2 + length));
    if (crc == get_le<std::uint16_t>(data + pos + kHeaderBytes + length)) {
      deliver(data + pos);
      pos += total;
    } else {
      // Resume at the byte after the first sync byte so that a corrupted length never swallows
      // the good frames behind it.
      ++stats_.crc_errors;
      ++stats_.bytes_skipped;
      ++pos;
    }
  }
  return pos;
}

void StreamParser::feed(std::span<const std::uint8_t> bytes) noexcept {
  stats_.bytes += bytes.size();
  while (!bytes.empty()) {
    if (buffered_ == 0 && bytes.size() >= kMaxFrameBytes) {
      // Fast path: parse straight from the caller's bytes, keep only the incomplete tail.
      const std::size_t used = parse(bytes.data(), bytes.size());
      bytes = bytes.subspan(used);
      std::memcpy(buffer_.data(), bytes.data(), bytes.size());
      buffered_ = bytes.size();
      return;
    }
    // Only what the buffered candidate still needs (its length is in its header): once it is
    // parsed the buffer is empty and the rest takes the fast path, not a copy of every chunk.
    std::size_t take = std::min(bytes.size(), buffer_.size() - buffered_);
    if (buffered_ > 0 && buffered_ < kHeaderBytes) {
      take = std::min(take, kHeaderBytes - buffered_);
    } else if (buffered_ >= kHeaderBytes) {
      const std::size_t total = kHeaderBytes + buffer_[3] + kCrcBytes;
      if (total > buffered_) take = std::min(take, total - buffered_);
    }
    std::memcpy(buffer_.data() + buffered_, bytes.data(), take);
    buffered_ += take;
    bytes = bytes.subspan(take);
    const std::size_t used = parse(buffer_.data(), buffered_);
    std::memmove(buffer_.data(), buffer_.data() + used, buffered_ - used);
    buffered_ -= used;
  }
}

void StreamParser::finish() noexcept {
  // An incomplete candidate at the end can never complete: drop its first byte and look again,
  // since a shorter valid frame may stand inside the bytes it claimed.
  std::size_t pos = 0;
  while (pos < buffered_) {
    pos += parse(buffer_.data() + pos, buffered_ - pos);
    if (pos < buffered_) {
      ++stats_.bytes_skipped;
      ++pos;
    }
  }
  buffered_ = 0;
}

}  // namespace hilt::rins_io
