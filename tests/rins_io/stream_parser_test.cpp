#include "rins_io/stream_parser.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "rins_io/byte_order.hpp"
#include "rins_io/codec.hpp"

namespace hilt::rins {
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

}  // namespace
}  // namespace hilt::rins
