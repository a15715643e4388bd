#include "rins_io/stream_parser.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "rins_io/byte_order.hpp"
#include "rins_io/codec.hpp"

namespace hilt::rins_io {
namespace {

struct Collector : FrameHandler {
  std::vector<std::uint32_t> nav_counters;
  std::vector<std::uint8_t> ids;
  void on_frame(const RawFrame& frame) override {
    ids.push_back(frame.id);
    if (frame.id == 0x01 && frame.payload.size() == 84) {
      nav_counters.push_back(get_le<std::uint32_t>(frame.payload.data()));
    }
  }
};

std::vector<std::uint8_t> nav_stream(std::uint32_t first, int count) {
  std::vector<std::uint8_t> out;
  for (int i = 0; i < count; ++i) {
    NavFrame m;
    m.counter = first + static_cast<std::uint32_t>(i);
    m.heading_deg = i * 0.1;
    encode(m, out);
  }
  return out;
}

TEST(StreamParser, FrameSplitAtEveryByteBoundary) {
  const auto bytes = nav_stream(100, 3);
  for (std::size_t cut = 0; cut <= bytes.size(); ++cut) {
    Collector c;
    StreamParser parser(c);
    parser.feed(std::span(bytes).first(cut));
    parser.feed(std::span(bytes).subspan(cut));
    parser.finish();
    EXPECT_EQ(c.nav_counters, (std::vector<std::uint32_t>{100, 101, 102})) << "cut at " << cut;
    EXPECT_EQ(parser.stats().bytes_skipped, 0u);
    EXPECT_EQ(parser.stats().crc_errors, 0u);
  }
}

TEST(StreamParser, CorruptedLengthDoesNotSwallowFollowingFrames) {
  auto bytes = nav_stream(0, 4);
  bytes[3] = 255;  // first frame's length byte
  Collector c;
  StreamParser parser(c);
  parser.feed(bytes);
  parser.finish();
  EXPECT_EQ(c.nav_counters, (std::vector<std::uint32_t>{1, 2, 3}));
  EXPECT_EQ(parser.stats().crc_errors, 1u);
  EXPECT_EQ(parser.stats().bytes_skipped, 90u);
  EXPECT_EQ(parser.stats().counter_gaps, 0u);  // 1, 2, 3 follow each other
}

TEST(StreamParser, CounterWrapIsNotAGapButADropIs) {
  auto bytes = nav_stream(0xFFFFFFFEu, 4);  // ..FE, ..FF, 0, 1
  auto more = nav_stream(5, 1);
  bytes.insert(bytes.end(), more.begin(), more.end());
  Collector c;
  StreamParser parser(c);
  parser.feed(bytes);
  parser.finish();
  EXPECT_EQ(parser.stats().nav, 5u);
  EXPECT_EQ(parser.stats().counter_gaps, 1u);
}

TEST(StreamParser, TruncatedLastFrameIsSkippedNotDelivered) {
  auto bytes = nav_stream(0, 2);
  bytes.resize(bytes.size() - 10);
  Collector c;
  StreamParser parser(c);
  parser.feed(bytes);
  parser.finish();
  EXPECT_EQ(parser.stats().nav, 1u);
  EXPECT_EQ(parser.stats().bytes_skipped, 90u - 10u);
  EXPECT_EQ(parser.stats().crc_errors, 0u);
}

TEST(StreamParser, ShortFrameInsideTruncatedTailIsFound) {
  auto bytes = nav_stream(0, 1);
  bytes.resize(20);  // a truncated NAV claiming 84 bytes
  encode(Ack{0x11, AckResult::kOk}, bytes);
  Collector c;
  StreamParser parser(c);
  parser.feed(bytes);
  parser.finish();
  EXPECT_EQ(parser.stats().other, 1u);
  EXPECT_EQ(parser.stats().bytes_skipped, 20u);
}

TEST(StreamParser, RandomGarbageBetweenFramesCountsExactly) {
  std::mt19937 rng(1);
  std::vector<std::uint8_t> bytes;
  std::uint64_t garbage = 0;
  for (int i = 0; i < 200; ++i) {
    encode(NavFrame{.counter = static_cast<std::uint32_t>(i)}, bytes);
    const int n = static_cast<int>(rng() % 40);
    for (int k = 0; k < n; ++k) bytes.push_back(static_cast<std::uint8_t>(rng() % 0xAA));
    garbage += static_cast<std::uint64_t>(n);
  }
  Collector c;
  StreamParser parser(c);
  for (std::size_t i = 0; i < bytes.size(); i += 7) {
    parser.feed(std::span(bytes).subspan(i, std::min<std::size_t>(7, bytes.size() - i)));
  }
  parser.finish();
  EXPECT_EQ(parser.stats().nav, 200u);
  EXPECT_EQ(parser.stats().bytes_skipped, garbage);
  EXPECT_EQ(parser.stats().bytes, bytes.size());
}

// Bytes of every delivered frame (header, payload, CRC) plus bytes_skipped must be the input.
struct Accounting : FrameHandler {
  std::uint64_t frame_bytes = 0;
  std::vector<std::uint32_t> nav_counters;
  std::vector<std::uint8_t> ids;
  void on_frame(const RawFrame& frame) override {
    frame_bytes += kHeaderBytes + frame.payload.size() + kCrcBytes;
    ids.push_back(frame.id);
    if (frame.id == 0x01 && frame.payload.size() == 84) {
      nav_counters.push_back(get_le<std::uint32_t>(frame.payload.data()));
    }
  }
};

LinkStats parse_all(std::span<const std::uint8_t> bytes, Accounting& a, std::size_t chunk = 0) {
  StreamParser parser(a);
  if (chunk == 0) chunk = bytes.size() + 1;
  for (std::size_t i = 0; i < bytes.size(); i += chunk) {
    parser.feed(bytes.subspan(i, std::min(chunk, bytes.size() - i)));
  }
  parser.finish();
  EXPECT_EQ(parser.stats().bytes, bytes.size());
  EXPECT_EQ(parser.stats().bytes, a.frame_bytes + parser.stats().bytes_skipped);
  return parser.stats();
}

TEST(StreamParser, MixedMessagesSplitAtEveryByteBoundaryAndFedByteByByte) {
  std::vector<std::uint8_t> bytes;
  encode(NavFrame{.counter = 7}, bytes);
  encode(ImuFrame{.counter = 7}, bytes);
  encode(Ack{0x10, AckResult::kOk}, bytes);
  encode(Stop{}, bytes);
  encode(NavFrame{.counter = 8}, bytes);
  for (std::size_t cut = 0; cut <= bytes.size(); ++cut) {
    Accounting a;
    StreamParser parser(a);
    parser.feed(std::span(bytes).first(cut));
    parser.feed(std::span(bytes).subspan(cut));
    parser.finish();
    ASSERT_EQ(a.ids, (std::vector<std::uint8_t>{0x01, 0x02, 0x81, 0x12, 0x01})) << "cut " << cut;
    EXPECT_EQ(parser.stats().nav, 2u);
    EXPECT_EQ(parser.stats().other, 3u);
    EXPECT_EQ(parser.stats().bytes_skipped, 0u);
  }
  Accounting a;
  const LinkStats s = parse_all(bytes, a, 1);
  EXPECT_EQ(a.nav_counters, (std::vector<std::uint32_t>{7, 8}));
  EXPECT_EQ(s.other, 3u);
}

TEST(StreamParser, EveryBitFlipLosesOnlyTheFlippedFrame) {
  const auto clean = nav_stream(10, 3);  // frames 10, 11, 12
  constexpr std::size_t kFrame = 90;
  for (std::size_t bit = 0; bit < kFrame * 8; ++bit) {
    auto bytes = clean;
    bytes[kFrame + bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));  // middle frame
    Accounting a;
    const LinkStats s = parse_all(bytes, a);
    // CRC-16 detects every single-bit error; a flipped sync byte is no candidate at all.
    ASSERT_EQ(a.nav_counters, (std::vector<std::uint32_t>{10, 12})) << "bit " << bit;
    EXPECT_EQ(s.other, 0u) << "bit " << bit;
    EXPECT_EQ(s.bytes_skipped, kFrame) << "bit " << bit;
    EXPECT_EQ(s.counter_gaps, 1u);
    EXPECT_LE(s.crc_errors, 2u) << "bit " << bit;
  }
}

TEST(StreamParser, SyncPatternInsidePayloadIsNotAFrameStart) {
  NavFrame m;
  m.counter = 0x55AA55AAu;  // payload starts AA 55 AA 55
  m.status = 0x55AA;
  m.inner_counts = 0x0155AAu;
  std::vector<std::uint8_t> bytes;
  encode(m, bytes);
  m.counter += 1;
  encode(m, bytes);
  for (std::size_t chunk : {1u, 3u, 89u, 1000u}) {
    Accounting a;
    const LinkStats s = parse_all(bytes, a, chunk);
    EXPECT_EQ(a.nav_counters, (std::vector<std::uint32_t>{0x55AA55AAu, 0x55AA55ABu}));
    EXPECT_EQ(s.crc_errors, 0u);
    EXPECT_EQ(s.bytes_skipped, 0u);
  }
  // After a corrupted first frame the parser tries the AA 55 inside its payload (a candidate that
  // fails its CRC), then finds the second frame intact.
  auto broken = bytes;
  broken[2] = 0x7E;  // id byte: the frame's CRC fails
  Accounting a;
  const LinkStats s = parse_all(broken, a);
  EXPECT_EQ(a.nav_counters, (std::vector<std::uint32_t>{0x55AA55ABu}));
  EXPECT_GE(s.crc_errors, 2u);
  EXPECT_EQ(s.bytes_skipped, 90u);
}

TEST(StreamParser, UnknownIdsAreSkippedByTheirLength) {
  std::vector<std::uint8_t> bytes;
  encode(NavFrame{.counter = 1}, bytes);
  std::vector<std::uint8_t> payload(200, 0xAA);  // full of sync bytes
  for (std::size_t i = 1; i < payload.size(); i += 2) payload[i] = 0x55;
  append_frame(0x7E, payload, bytes);
  append_frame(0xC3, {}, bytes);                            // unknown id, empty payload
  append_frame(0x01, std::span(payload).first(40), bytes);  // NAV id, wrong length: "other"
  encode(NavFrame{.counter = 2}, bytes);
  Accounting a;
  const LinkStats s = parse_all(bytes, a, 17);
  EXPECT_EQ(a.ids, (std::vector<std::uint8_t>{0x01, 0x7E, 0xC3, 0x01, 0x01}));
  EXPECT_EQ(a.nav_counters, (std::vector<std::uint32_t>{1, 2}));
  EXPECT_EQ(s.nav, 2u);
  EXPECT_EQ(s.other, 3u);
  EXPECT_EQ(s.crc_errors, 0u);
  EXPECT_EQ(s.bytes_skipped, 0u);
  EXPECT_EQ(s.counter_gaps, 0u);  // the wrong-length NAV is not a NAV frame for the counters
}

TEST(StreamParser, UniformRandomBytesAreAllAccountedAndChunkingDoesNotMatter) {
  std::mt19937 rng(42);
  std::vector<std::uint8_t> bytes;
  for (int i = 0; i < 300; ++i) {
    encode(NavFrame{.counter = static_cast<std::uint32_t>(i)}, bytes);
    const int n = static_cast<int>(rng() % 64);
    for (int k = 0; k < n; ++k) {
      // Any byte value, with extra sync bytes so that false candidates are frequent.
      const auto r = rng();
      bytes.push_back(r % 5 == 0   ? kSync0
                      : r % 5 == 1 ? kSync1
                                   : static_cast<std::uint8_t>(r >> 8));
    }
  }
  Accounting whole;
  const LinkStats reference = parse_all(bytes, whole);
  EXPECT_GE(reference.nav, 290u);  // a false candidate may swallow a few frames' starts, rarely
  for (std::size_t chunk : {1u, 2u, 7u, 90u, 261u, 262u, 1000u, 4096u, 10007u}) {
    Accounting a;
    EXPECT_EQ(parse_all(bytes, a, chunk), reference) << "chunk " << chunk;
    EXPECT_EQ(a.nav_counters, whole.nav_counters);
  }
}

TEST(StreamParser, TruncatedFrameInTheMiddleDoesNotHideTheNext) {
  auto bytes = nav_stream(0, 1);
  bytes.resize(50);  // frame 0 cut short
  auto more = nav_stream(1, 2);
  bytes.insert(bytes.end(), more.begin(), more.end());
  Accounting a;
  const LinkStats s = parse_all(bytes, a, 64);
  EXPECT_EQ(a.nav_counters, (std::vector<std::uint32_t>{1, 2}));
  EXPECT_EQ(s.bytes_skipped, 50u);
  EXPECT_EQ(s.crc_errors, 1u);  // the truncated candidate's claimed frame fails its CRC
}

TEST(StreamParser, EmptyAndTinyInputs) {
  for (std::vector<std::uint8_t> bytes : {std::vector<std::uint8_t>{},
                                          {kSync0},
                                          {kSync0, kSync1},
                                          {kSync0, kSync1, 0x01},
                                          {kSync0, kSync0, kSync0}}) {
    Accounting a;
    const LinkStats s = parse_all(bytes, a, 1);
    EXPECT_EQ(s.bytes_skipped, bytes.size());
    EXPECT_EQ(s.nav + s.other, 0u);
  }
}

}  // namespace
}  // namespace hilt::rins_io
