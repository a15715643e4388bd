// libFuzzer target for the stream parser (built only with HILT_FUZZ, preset `fuzz`).
// Input: byte 0 chooses the chunking, the rest is the stream. Checks the parser's invariants:
//  - every input byte is accounted for: bytes == bytes of delivered frames + bytes_skipped;
//  - nav + other == frames delivered, and every delivered frame has a valid CRC;
//  - the result does not depend on how the stream is split into chunks;
//  - decoding any delivered payload never fails on a known id with the ICD's length.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <vector>

#include "rins_io/byte_order.hpp"
#include "rins_io/codec.hpp"
#include "rins_io/stream_parser.hpp"

namespace {

using hilt::rins_io::LinkStats;
using hilt::rins_io::RawFrame;

struct Recorder : hilt::rins_io::FrameHandler {
  std::vector<std::uint8_t> frames;  // every delivered frame, re-encoded: id, length, payload
  std::uint64_t count = 0;
  std::uint64_t frame_bytes = 0;
  void on_frame(const RawFrame& frame) override {
    ++count;
    frame_bytes += hilt::rins_io::kHeaderBytes + frame.payload.size() + hilt::rins_io::kCrcBytes;
    frames.push_back(frame.id);
    frames.push_back(static_cast<std::uint8_t>(frame.payload.size()));
    frames.insert(frames.end(), frame.payload.begin(), frame.payload.end());
    // The parser only delivers frames whose CRC it checked: recompute it from the payload.
    const std::uint8_t* crc_at = frame.payload.data() + frame.payload.size();
    std::vector<std::uint8_t> covered{frame.id, static_cast<std::uint8_t>(frame.payload.size())};
    covered.insert(covered.end(), frame.payload.begin(), frame.payload.end());
    if (hilt::rins_io::crc16_ccitt_false(covered) != hilt::rins_io::get_le<std::uint16_t>(crc_at)) {
      std::fprintf(stderr, "delivered a frame with a bad CRC\n");
      std::abort();
    }
    hilt::rins_io::Message message;
    const int expected = hilt::rins_io::payload_size(frame.id);
    const auto status = hilt::rins_io::decode(frame.id, frame.payload, message);
    if (expected >= 0 && static_cast<std::size_t>(expected) == frame.payload.size() &&
        status != hilt::rins_io::DecodeStatus::kOk) {
      std::fprintf(stderr, "decode failed on a well-formed payload\n");
      std::abort();
    }
  }
};

void check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "invariant violated: %s\n", what);
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::size_t chunk = 1 + data[0] % 97;  // 1..97 bytes per feed, includes odd sizes
  const std::span<const std::uint8_t> stream(data + 1, size - 1);

  Recorder whole;
  hilt::rins_io::StreamParser one_shot(whole);
  one_shot.feed(stream);
  one_shot.finish();

  Recorder pieces;
  hilt::rins_io::StreamParser chunked(pieces);
  for (std::size_t at = 0; at < stream.size(); at += chunk) {
    chunked.feed(stream.subspan(at, std::min(chunk, stream.size() - at)));
  }
  chunked.finish();

  for (const auto* p : {&one_shot, &chunked}) {
    const LinkStats& s = p->stats();
    const Recorder& r = p == &one_shot ? whole : pieces;
    check(s.bytes == stream.size(), "bytes == input size");
    check(s.bytes == r.frame_bytes + s.bytes_skipped, "bytes == frame bytes + bytes_skipped");
    check(s.nav + s.other == r.count, "nav + other == frames delivered");
    check(s.counter_gaps <= (s.nav == 0 ? 0 : s.nav - 1), "counter_gaps < nav");
    check(s.crc_errors <= s.bytes_skipped, "each CRC error skips at least one byte");
  }
  check(one_shot.stats() == chunked.stats(), "stats independent of chunking");
  check(whole.frames == pieces.frames, "frames independent of chunking");
  return 0;
}
