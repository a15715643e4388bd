// The one pump: bytes as received, frames through the parser and typed events at their byte
// offsets, in order, to every consumer; a unit restart decided once, from the link or the counters.
#include "rins_io/link_pump.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <deque>
#include <string>

#include "core/error.hpp"
#include "pty_pair.hpp"
#include "rins_io/codec.hpp"
#include "rins_io/serial_link.hpp"
#include "tests/support/eventually.hpp"

namespace hilt::rins_io {
namespace {

using namespace std::chrono_literals;
using hilt::testing::eventually;
using ::testing::ElementsAre;

constexpr std::uint64_t kFrame = kHeaderBytes + kNavPayloadBytes + kCrcBytes;  // 90

std::vector<std::uint8_t> nav_frames(std::uint32_t first, int count) {
  std::vector<std::uint8_t> out;
  for (int i = 0; i < count; ++i)
    encode(NavFrame{.counter = first + static_cast<std::uint32_t>(i)}, out);
  return out;
}

// A link that returns the queued chunks with the events queued beside each.
class ScriptedLink final : public Link {
 public:
  ReadResult read_some(std::span<std::uint8_t> buffer, std::chrono::milliseconds) override {
    if (chunks.empty()) return {};
    auto [bytes, events] = std::move(chunks.front());
    chunks.pop_front();
    std::copy(bytes.begin(), bytes.end(), buffer.begin());
    fresh_ = std::move(events);
    return {bytes.size(), std::chrono::steady_clock::now()};
  }
  void write(std::span<const std::uint8_t>) override {}
  void close() noexcept override {}
  std::string description() const override { return "scripted"; }
  std::vector<LinkEvent> take_events() override { return std::exchange(fresh_, {}); }
  std::deque<std::pair<std::vector<std::uint8_t>, std::vector<LinkEvent>>> chunks;

 private:
  std::vector<LinkEvent> fresh_;
};

// What a consumer saw, in order: "bytes 270" and "unit_restart@270 (bytes so far 270)".
struct Journal final : ByteSink, FrameHandler {
  void on_bytes(std::span<const std::uint8_t> bytes) override {
    seen += bytes.size();
    entries.push_back("bytes " + std::to_string(bytes.size()));
  }
  void on_link_event(const LinkEvent& e) override {
    events.push_back(e);
    entries.push_back(std::string(to_string(e.kind)) + "@" + std::to_string(e.byte_offset) +
                      " after " + std::to_string(seen));
    if (throw_on_event) throw hilt::Error("stop at " + std::string(to_string(e.kind)));
  }
  void on_frame(const RawFrame& f) override { frames += f.id == 0x01; }
  std::uint64_t seen = 0;
  int frames = 0;
  bool throw_on_event = false;
  std::vector<std::string> entries;
  std::vector<LinkEvent> events;
};

TEST(LinkPump, EventsComeBetweenTheBytesAtTheirOffsetsInOrderToEveryConsumer) {
  ScriptedLink link;
  link.chunks.push_back({nav_frames(0, 10),
                         {{0, LinkEventKind::kFifoOverflow, "a"},
                          {3 * kFrame, LinkEventKind::kCounterJump, "b"},
                          {3 * kFrame, LinkEventKind::kLinkLost, "c"},
                          {12 * kFrame, LinkEventKind::kLinkRestored, "d"}}});  // beyond: waits
  link.chunks.push_back({nav_frames(10, 5), {}});
  LinkPump pump(&link);
  Journal first, second;
  pump.add_sink(first);
  pump.add_frames(first);
  pump.add_sink(second);
  EXPECT_EQ(pump.poll(0ms), 10 * kFrame);
  EXPECT_EQ(pump.poll(0ms), 5 * kFrame);
  EXPECT_EQ(pump.poll(0ms), 0u);
  EXPECT_THAT(first.entries,
              ElementsAre("fifo_overflow@0 after 0", "bytes 270", "counter_jump@270 after 270",
                          "link_lost@270 after 270", "bytes 630", "bytes 180",
                          "link_restored@1080 after 1080", "bytes 270"));
  EXPECT_EQ(second.entries, first.entries);
  EXPECT_EQ(first.frames, 15);
  EXPECT_EQ(second.frames, 0);  // a sink only, not a frame handler
  EXPECT_EQ(pump.offset(), 15 * kFrame);
  EXPECT_EQ(pump.stats().nav, 15u);
}

TEST(LinkPump, ARestartIsDecidedOnceFromTheCountersAtThePieceThatShowedIt) {
  LinkPump pump;
  Journal j;
  pump.add_sink(j);
  pump.deliver(nav_frames(30000, 124));
  pump.deliver(nav_frames(0, 10));  // the counter began again: confirmed by the frames after it
  pump.deliver(nav_frames(10, 300));
  ASSERT_EQ(j.events.size(), 1u);
  EXPECT_EQ(j.events[0].kind, LinkEventKind::kUnitRestart);
  EXPECT_EQ(j.events[0].byte_offset, 124 * kFrame);
  EXPECT_THAT(j.events[0].detail,
              ::testing::HasSubstr("after counter 30123 (unit time 150.615 s), counting again "
                                   "from 0"));
}

TEST(LinkPump, ARestartTheLinkReportsIsTheOnlyOneEvenWhenTheCountersShowItToo) {
  LinkPump pump;
  Journal j;
  pump.add_sink(j);
  pump.deliver(nav_frames(30000, 124));
  pump.deliver(nav_frames(0, 50), {}, {{124 * kFrame, LinkEventKind::kUnitRestart, "boot id"}});
  ASSERT_EQ(j.events.size(), 1u);
  EXPECT_EQ(j.events[0].detail, "boot id");
  EXPECT_EQ(j.entries.front(), "bytes " + std::to_string(124 * kFrame));
}

TEST(LinkPump, OneCorruptedCounterIsNoRestart) {
  LinkPump pump;
  Journal j;
  pump.add_sink(j);
  std::vector<std::uint8_t> bytes = nav_frames(500, 5);
  const std::vector<std::uint8_t> odd = nav_frames(7, 1), more = nav_frames(505, 20);
  bytes.insert(bytes.end(), odd.begin(), odd.end());
  bytes.insert(bytes.end(), more.begin(), more.end());
  pump.deliver(bytes);
  EXPECT_TRUE(j.events.empty());
}

TEST(LinkPump, AConsumerThatThrowsDoesNotKeepTheOthersFromTheStream) {
  LinkPump pump;
  Journal stops, records;
  stops.throw_on_event = true;
  pump.add_sink(stops);
  pump.add_sink(records);
  EXPECT_THROW(pump.deliver(nav_frames(0, 4), {}, {{kFrame, LinkEventKind::kLinkLost, "gone"}}),
               hilt::Error);
  EXPECT_THAT(records.entries, ElementsAre("bytes 90", "link_lost@90 after 90"));
  pump.remove_sink(stops);
  pump.deliver(nav_frames(4, 1));
  EXPECT_EQ(records.entries.back(), "bytes 90");
  EXPECT_EQ(stops.entries.size(), 2u);  // removed: nothing more
}

// Over a real pty: every byte to the raw sink before the parser, and reception times in order.
struct Recorder : ByteSink, FrameHandler {
  const LinkPump* pump = nullptr;
  std::vector<std::uint8_t> raw;
  std::vector<SteadyTime> times;
  std::vector<std::size_t> raw_seen_at_frame;
  void on_bytes(std::span<const std::uint8_t> bytes) override {
    raw.insert(raw.end(), bytes.begin(), bytes.end());
    times.push_back(pump->last_received_at());
  }
  void on_frame(const RawFrame&) override { raw_seen_at_frame.push_back(raw.size()); }
};

TEST(LinkPump, RawSinkSeesEveryByteBeforeTheParserAndFramesAreCounted) {
  testing::PtyPair pty;
  SerialLink link(SerialSettings{.device = pty.slave_path()});
  Recorder rec;
  LinkPump pump(link, rec, &rec);
  rec.pump = &pump;
  std::vector<std::uint8_t> bytes{0x00, 0xAA, 0x13};  // garbage first
  for (std::uint32_t i = 0; i < 100; ++i) encode(NavFrame{.counter = i}, bytes);
  encode(Ack{0x12, AckResult::kOk}, bytes);
  const auto before = std::chrono::steady_clock::now();
  pty.write(bytes);
  (void)eventually(
      [&] {
        if (rec.raw.size() >= bytes.size()) return true;
        pump.poll(100ms);
        return rec.raw.size() >= bytes.size();
      },
      5s, 0ms);
  EXPECT_EQ(pump.poll(50ms), 0u);  // silence: a timeout, no bytes, no error
  pump.finish();
  EXPECT_TRUE(rec.raw == bytes);
  ASSERT_EQ(rec.raw_seen_at_frame.size(), 101u);
  for (std::size_t i = 0; i < rec.raw_seen_at_frame.size(); ++i) {
    // frame i ends at byte 3 + 90 (i + 1) (the ACK at 3 + 9000 + 8): already in the raw sink
    const std::size_t end = i < 100 ? 3 + 90 * (i + 1) : bytes.size();
    EXPECT_GE(rec.raw_seen_at_frame[i], end) << i;
  }
  EXPECT_EQ(pump.stats().nav, 100u);
  EXPECT_EQ(pump.stats().other, 1u);
  EXPECT_EQ(pump.stats().bytes_skipped, 3u);
  EXPECT_TRUE(std::is_sorted(rec.times.begin(), rec.times.end()));
  EXPECT_GE(rec.times.front(), before);
  EXPECT_EQ(pump.last_received_at(), rec.times.back());
  EXPECT_EQ(pump.link(), &link);
}

}  // namespace
}  // namespace hilt::rins_io
