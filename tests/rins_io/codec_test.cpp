#include "rins_io/codec.hpp"

#include <gtest/gtest.h>

#include <string_view>
#include <vector>

#include "rins_io/byte_order.hpp"

namespace hilt::rins_io {
namespace {

TEST(Crc16CcittFalse, IcdCheckValue) {
  constexpr std::string_view kCheck = "123456789";
  EXPECT_EQ(crc16_ccitt_false(
                std::span(reinterpret_cast<const std::uint8_t*>(kCheck.data()), kCheck.size())),
            0x29B1);
}

NavFrame sample_nav() {
  NavFrame m;
  m.counter = 0xFFFFFFFEu;
  m.status = kStatusNavValid | kStatusGimbalsMoving | (3 << kStatusStepShift);
  m.heading_deg = 359.9999;
  m.pitch_deg = -0.25;
  m.roll_deg = 12.5;
  m.vel_east_mps = 0.016;
  m.vel_north_mps = -1e-5;
  m.vel_up_mps = 0;
  m.lat_deg = 40.0;
  m.lon_deg = 116.0;
  m.height_m = 50.0f;
  m.inner_counts = (1u << 26) - 1;
  m.outer_counts = 1u << 25;
  return m;
}

template <class M>
void expect_round_trip(const M& original, std::size_t payload_bytes) {
  const auto frame = encode_frame(original);
  ASSERT_EQ(frame.size(), kHeaderBytes + payload_bytes + kCrcBytes);
  EXPECT_EQ(frame[0], kSync0);
  EXPECT_EQ(frame[1], kSync1);
  EXPECT_EQ(frame[3], payload_bytes);
  Message decoded;
  ASSERT_EQ(decode(frame[2], std::span(frame).subspan(4, payload_bytes), decoded),
            DecodeStatus::kOk);
  ASSERT_TRUE(std::holds_alternative<M>(decoded));
  EXPECT_EQ(std::get<M>(decoded), original);
  EXPECT_EQ(payload_size(frame[2]), static_cast<int>(payload_bytes));
}

TEST(Codec, EveryMessageRoundTrips) {
  expect_round_trip(sample_nav(), 84);
  expect_round_trip(ImuFrame{7, {1e-5, -2e-5, 3e-9}, {0.049, -0.0001, 1e-7}}, 52);
  expect_round_trip(Ack{0x13, AckResult::kOutOfRange}, 2);
  expect_round_trip(SetScheme{12.0f, 4, 30.0f, 180.0f}, 16);
  expect_round_trip(StartScheme{}, 0);
  expect_round_trip(Stop{}, 0);
  expect_round_trip(SetCompensation{3.5e-4, 5.2e-4}, 16);
  expect_round_trip(NavReset{40.0, 116.0, 50.0f}, 20);
}

TEST(Codec, NavFieldsAtIcdOffsets) {
  const auto frame = encode_frame(sample_nav());
  const std::uint8_t* p = frame.data() + 4;
  EXPECT_EQ(p[0], 0xFE);  // counter, little-endian
  EXPECT_EQ(p[3], 0xFF);
  EXPECT_EQ(p[4], 0x03);  // status low byte: valid | moving
  EXPECT_EQ(p[5], 0x03);  // step 3 in bits 8..11
  EXPECT_EQ(p[6], 0);     // reserved
  EXPECT_EQ(sample_nav().scheme_step(), 3);
  // f32 height 50.0 = 0x42480000 at offset 72
  EXPECT_EQ(p[72], 0x00);
  EXPECT_EQ(p[75], 0x42);
  EXPECT_EQ(p[74], 0x48);
}

TEST(Codec, WrongLengthAndUnknownIdAreReported) {
  Message out;
  const std::uint8_t bytes[3] = {1, 2, 3};
  EXPECT_EQ(decode(0x13, std::span(bytes, 3), out), DecodeStatus::kBadLength);
  EXPECT_EQ(decode(0x77, std::span(bytes, 3), out), DecodeStatus::kUnknownId);
  EXPECT_EQ(message_name(0x14), "NAV_RESET");
  EXPECT_EQ(message_id(Command{SetCompensation{}}), 0x13);
}

}  // namespace
}  // namespace hilt::rins_io

namespace hilt::rins_io {
namespace {

// Every length takes its own path through the folding (16-byte blocks after a first partial one;
// tables below 16 bytes and beyond 1024), and every start its own alignment.
TEST(Crc16CcittFalse, MatchesBoostAtEveryLengthAndAlignment) {
  std::vector<std::uint8_t> bytes(1300);
  std::uint32_t x = 12345;
  for (auto& b : bytes) b = static_cast<std::uint8_t>((x = x * 1664525u + 1013904223u) >> 24);
  for (std::size_t start = 0; start < 17; ++start) {
    for (std::size_t n = 0; start + n <= bytes.size(); ++n) {
      const auto span = std::span(bytes).subspan(start, n);
      ASSERT_EQ(crc16_ccitt_false(span), crc16_ccitt_false_boost(span))
          << "length " << n << " start " << start;
    }
  }
  const std::vector<std::uint8_t> ones(300, 0xFF), zeros(300, 0);
  EXPECT_EQ(crc16_ccitt_false(ones), crc16_ccitt_false_boost(ones));
  EXPECT_EQ(crc16_ccitt_false(zeros), crc16_ccitt_false_boost(zeros));
  constexpr std::string_view kCheck = "123456789";
  EXPECT_EQ(crc16_ccitt_false_boost(
                std::span(reinterpret_cast<const std::uint8_t*>(kCheck.data()), kCheck.size())),
            0x29B1);
  EXPECT_EQ(crc16_ccitt_false({}), 0xFFFF);  // init value, nothing processed
}

TEST(Codec, FrameLayoutAndCrcByteOrder) {
  const auto frame = encode_frame(Ack{0x10, AckResult::kBusy});
  ASSERT_EQ(frame.size(), 8u);
  EXPECT_EQ(frame[2], 0x81);
  EXPECT_EQ(frame[3], 2);
  EXPECT_EQ(frame[4], 0x10);
  EXPECT_EQ(frame[5], 3);
  const std::uint16_t crc = crc16_ccitt_false(std::span(frame).subspan(2, 4));
  EXPECT_EQ(frame[6], crc & 0xFF);  // CRC little-endian
  EXPECT_EQ(frame[7], crc >> 8);
}

TEST(Codec, SetSchemePayloadAtIcdOffsets) {
  const auto frame = encode_frame(SetScheme{6.0f, 4, 30.0f, 180.0f});
  const std::uint8_t* p = frame.data() + 4;
  EXPECT_EQ(get_le<float>(p + 0), 6.0f);
  EXPECT_EQ(get_le<std::uint16_t>(p + 4), 4);
  EXPECT_EQ(get_le<std::uint16_t>(p + 6), 0);  // reserved
  EXPECT_EQ(get_le<float>(p + 8), 30.0f);
  EXPECT_EQ(get_le<float>(p + 12), 180.0f);
}

TEST(Codec, AckTextsNameTheReason) {
  EXPECT_EQ(ack_result_text(AckResult::kOutOfRange), "value out of range");
  EXPECT_EQ(ack_result_text(AckResult::kBusy), "busy (scheme running)");
  EXPECT_EQ(ack_result_text(static_cast<AckResult>(9)), "unknown result code");
  EXPECT_EQ(message_name(0x99), "unknown");
  EXPECT_EQ(payload_size(0x99), -1);
}

}  // namespace
}  // namespace hilt::rins_io
