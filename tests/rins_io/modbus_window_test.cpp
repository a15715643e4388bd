// One RINS-MB-1 record window judged against what the unit link acknowledged, and its records
// re-framed (rins_io/modbus_window.hpp): the ICD's window layout, registers 200..
#include "rins_io/modbus_window.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "rins_io/rins_mb1.hpp"
#include "rins_io/stream_parser.hpp"

namespace hilt::rins_io::mb1 {
namespace {

// A window of `n` records of `size` registers from counter `first`; record i's register j is
// (i << 8) | j, so that every byte says where it came from.
std::vector<std::uint16_t> window(std::uint32_t first, int n, std::uint16_t overflow,
                                  int size = kNavRecord) {
  // The registers a poll reads, or more when `n` is more than a window holds (a reply out of step).
  std::vector<std::uint16_t> w(
      static_cast<std::size_t>(std::max(window_registers(size), kWindowHeader + n * size)), 0);
  w[0] = static_cast<std::uint16_t>(first >> 16);
  w[1] = static_cast<std::uint16_t>(first & 0xFFFF);
  w[2] = static_cast<std::uint16_t>(n);
  w[3] = overflow;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < size; ++j)
      w[static_cast<std::size_t>(kWindowHeader + i * size + j)] =
          static_cast<std::uint16_t>((i << 8) | j);
  return w;
}

struct Frames : FrameHandler {
  std::vector<std::pair<std::uint8_t, std::vector<std::uint8_t>>> got;
  void on_frame(const RawFrame& f) override {
    got.emplace_back(f.id, std::vector<std::uint8_t>(f.payload.begin(), f.payload.end()));
  }
};

TEST(ModbusWindow, TheNextRecordsAreDeliveredAndAcknowledged) {
  const WindowState s{.ack = 0x0001FFFF, .last_overflow = 7, .stale_in_a_row = 1};
  const auto w = window(0x00020000, 2, 7);
  const WindowVerdict v = judge_window(w, kNavRecord, s);
  EXPECT_EQ(v.kind, WindowKind::kNext);
  EXPECT_EQ(v.first, 0x00020000u);
  EXPECT_EQ(v.records, 2);
  const WindowState next = after(s, v);
  EXPECT_EQ(next.ack, 0x00020001u);
  EXPECT_EQ(next.last_overflow, 7);
  EXPECT_EQ(next.stale_in_a_row, 0);
}

TEST(ModbusWindow, EmptyOutOfStepAndUnknownRecordSizes) {
  const WindowState s{.ack = 10};
  EXPECT_EQ(judge_window(window(11, 0, 0), kNavRecord, s).kind, WindowKind::kEmpty);
  EXPECT_EQ(judge_window(window(11, 3, 0), kNavRecord, s).kind, WindowKind::kOutOfStep);
  EXPECT_EQ(judge_window(window(11, 2, 0, kNavImuRecord), kNavImuRecord, s).kind,
            WindowKind::kOutOfStep);  // one 68-register record per window
  EXPECT_EQ(judge_window(window(11, 1, 0), 50, s).kind, WindowKind::kOutOfStep);
  const std::vector<std::uint16_t> header_only{0, 11, 1, 0};
  EXPECT_EQ(judge_window(header_only, kNavRecord, s).kind, WindowKind::kOutOfStep);
  EXPECT_EQ(judge_window(std::vector<std::uint16_t>{0, 11}, kNavRecord, s).kind,
            WindowKind::kOutOfStep);
  EXPECT_EQ(after(s, judge_window(window(11, 3, 0), kNavRecord, s)).ack, 10u);
}

TEST(ModbusWindow, AGapTheOverflowCountExplainsIsLostRecordsOtherwiseAJump) {
  const WindowState s{.ack = 100, .last_overflow = 0xFFFE};
  // 5 records skipped, the overflow count went 0xFFFE -> 3 (5, wrapping at 2^16).
  WindowVerdict v = judge_window(window(106, 2, 3), kNavRecord, s);
  EXPECT_EQ(v.kind, WindowKind::kOverflow);
  EXPECT_EQ(v.gap, 5u);
  EXPECT_EQ(v.discarded, 5);
  EXPECT_EQ(after(s, v).last_overflow, 3);
  v = judge_window(window(107, 2, 3), kNavRecord, s);  // 6 skipped, 5 discarded
  EXPECT_EQ(v.kind, WindowKind::kJump);
  EXPECT_EQ(v.gap, 6u);
  EXPECT_EQ(after(s, v).ack, 108u);
}

TEST(ModbusWindow, StaleTwiceIsRefusedTheThirdTimeANewStream) {
  WindowState s{.ack = 500, .last_overflow = 0};
  const auto old = window(499, 2, 0);
  WindowVerdict v = judge_window(old, kNavRecord, s);
  EXPECT_EQ(v.kind, WindowKind::kStale);
  s = after(s, v);
  EXPECT_EQ(s.stale_in_a_row, 1);
  EXPECT_EQ(s.ack, 500u);
  v = judge_window(old, kNavRecord, s);
  EXPECT_EQ(v.kind, WindowKind::kStale);
  s = after(s, v);
  v = judge_window(old, kNavRecord, s);
  EXPECT_EQ(v.kind, WindowKind::kStaleNewStream);
  s = after(s, v);
  EXPECT_EQ(s.ack, 500u);  // 499 and 500 delivered: the new stream's
  EXPECT_EQ(s.stale_in_a_row, 0);
  // The counter wraps at 2^32: 0 follows 0xFFFFFFFF.
  EXPECT_EQ(judge_window(window(0, 1, 0), kNavRecord, WindowState{.ack = 0xFFFFFFFFu}).kind,
            WindowKind::kNext);
}

TEST(ModbusWindow, RecordsBecomeNavAndImuFramesHighByteFirst) {
  for (const int size : {kNavRecord, kNavImuRecord}) {
    const int n = records_per_window(size);
    const auto w = window(1, n, 0, size);
    const WindowVerdict v = judge_window(w, size, WindowState{.ack = 0});
    std::vector<std::uint8_t> bytes;
    append_window_frames(w, size, v, bytes);
    Frames frames;
    StreamParser parser(frames);
    parser.feed(bytes);
    parser.finish();
    EXPECT_EQ(parser.stats().bytes_skipped, 0u);
    EXPECT_EQ(parser.stats().crc_errors, 0u);
    const std::size_t per_record = size == kNavImuRecord ? 2 : 1;
    ASSERT_EQ(frames.got.size(), per_record * static_cast<std::size_t>(n)) << size;
    for (int i = 0; i < n; ++i) {
      const auto& nav = frames.got[per_record * static_cast<std::size_t>(i)];
      EXPECT_EQ(nav.first, 0x01);
      ASSERT_EQ(nav.second.size(), kNavPayloadBytes);
      EXPECT_EQ(nav.second[0], i);  // register 0 of record i: (i << 8) | 0, high byte first
      EXPECT_EQ(nav.second[1], 0);
      EXPECT_EQ(nav.second[83], 41);
      if (size == kNavImuRecord) {
        const auto& imu = frames.got[2 * static_cast<std::size_t>(i) + 1];
        EXPECT_EQ(imu.first, 0x02);
        ASSERT_EQ(imu.second.size(), kImuPayloadBytes);
        EXPECT_EQ(imu.second[1], 42);  // the IMU payload starts at the record's register 42
        EXPECT_EQ(imu.second[51], 67);
      }
    }
  }
  // A window that delivers nothing appends nothing.
  std::vector<std::uint8_t> none;
  const auto w = window(1, 3, 0);
  append_window_frames(w, kNavRecord, judge_window(w, kNavRecord, WindowState{}), none);
  EXPECT_TRUE(none.empty());
}

}  // namespace
}  // namespace hilt::rins_io::mb1
