#include "rins_io/link_receiver.hpp"

#include <gtest/gtest.h>

#include "pty_pair.hpp"
#include "rins_io/codec.hpp"
#include "rins_io/serial_link.hpp"

namespace hilt::rins {
namespace {

using namespace std::chrono_literals;

// Records the raw bytes with their reception times and, for each frame, how many raw bytes had
// been seen when it arrived.
struct Recorder : ByteSink, FrameHandler {
  const LinkReceiver* receiver = nullptr;
  std::vector<std::uint8_t> raw;
  std::vector<SteadyTime> times;
  std::vector<std::size_t> raw_seen_at_frame;
  void on_bytes(std::span<const std::uint8_t> bytes) override {
    raw.insert(raw.end(), bytes.begin(), bytes.end());
    times.push_back(receiver->last_received_at());
  }
  void on_frame(const RawFrame&) override { raw_seen_at_frame.push_back(raw.size()); }
};

TEST(LinkReceiver, RawSinkSeesEveryByteBeforeTheParserAndFramesAreCounted) {
  testing::PtyPair pty;
  SerialLink link(SerialSettings{.device = pty.slave_path()});
  Recorder rec;
  LinkReceiver receiver(link, rec, &rec);
  rec.receiver = &receiver;
  std::vector<std::uint8_t> bytes{0x00, 0xAA, 0x13};  // garbage first
  for (std::uint32_t i = 0; i < 100; ++i) encode(NavFrame{.counter = i}, bytes);
  encode(Ack{0x12, AckResult::kOk}, bytes);
  const auto before = std::chrono::steady_clock::now();
  pty.write(bytes);
  const auto deadline = before + 5s;
  while (rec.raw.size() < bytes.size() && std::chrono::steady_clock::now() < deadline) {
    receiver.poll(100ms);
  }
  EXPECT_EQ(receiver.poll(50ms), 0u);  // silence: a timeout, no bytes, no error
  receiver.finish();
  EXPECT_TRUE(rec.raw == bytes);
  ASSERT_EQ(rec.raw_seen_at_frame.size(), 101u);
  for (std::size_t i = 0; i < rec.raw_seen_at_frame.size(); ++i) {
    // frame i ends at byte 3 + 90 (i + 1) (the ACK at 3 + 9000 + 8): already in the raw sink
    const std::size_t end = i < 100 ? 3 + 90 * (i + 1) : bytes.size();
    EXPECT_GE(rec.raw_seen_at_frame[i], end) << i;
  }
  EXPECT_EQ(receiver.stats().nav, 100u);
  EXPECT_EQ(receiver.stats().other, 1u);
  EXPECT_EQ(receiver.stats().bytes_skipped, 3u);
  EXPECT_TRUE(std::is_sorted(rec.times.begin(), rec.times.end()));
  EXPECT_GE(rec.times.front(), before);
  EXPECT_EQ(receiver.last_received_at(), rec.times.back());
  EXPECT_EQ(&receiver.link(), &link);
}

}  // namespace
}  // namespace hilt::rins
