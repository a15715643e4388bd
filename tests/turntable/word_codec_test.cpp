// The 32-bit codec against fixed vectors for all four word orders (libmodbus 3.1.6's float setters
// are broken, so these vectors are the reference, computed from the IEEE 754 encoding).
#include "turntable/word_codec.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"

namespace hilt::turntable {
namespace {

struct Vector {
  float value;
  WordOrder order;
  std::uint16_t w0;
  std::uint16_t w1;
};

// 24.2f = 0x41C1999A, 123456.0f = 0x47F12000, -1.5f = 0xBFC00000.
const Vector kVectors[] = {
    {24.2f, WordOrder::kABCD, 0x41C1, 0x999A},     {24.2f, WordOrder::kCDAB, 0x999A, 0x41C1},
    {24.2f, WordOrder::kBADC, 0xC141, 0x9A99},     {24.2f, WordOrder::kDCBA, 0x9A99, 0xC141},
    {123456.0f, WordOrder::kABCD, 0x47F1, 0x2000}, {123456.0f, WordOrder::kCDAB, 0x2000, 0x47F1},
    {123456.0f, WordOrder::kBADC, 0xF147, 0x0020}, {123456.0f, WordOrder::kDCBA, 0x0020, 0xF147},
    {-1.5f, WordOrder::kABCD, 0xBFC0, 0x0000},     {-1.5f, WordOrder::kDCBA, 0x0000, 0xC0BF},
};

TEST(WordCodec, FloatVectorsEncodeAndDecode) {
  for (const Vector& v : kVectors) {
    const auto words = encode_f32(v.value, v.order);
    EXPECT_EQ(words[0], v.w0) << v.value << " " << to_string(v.order);
    EXPECT_EQ(words[1], v.w1) << v.value << " " << to_string(v.order);
    const std::array<std::uint16_t, 2> in{v.w0, v.w1};
    EXPECT_EQ(decode_f32(in, v.order), v.value) << to_string(v.order);
  }
}

TEST(WordCodec, BrokenLibmodbusSetterOutputIsNotOurAbcd) {
  // libmodbus 3.1.6 modbus_set_float_abcd(24.2) writes C141 9A99, which reads back as -12.100244
  // in ABCD: that is what our codec must not produce.
  const std::array<std::uint16_t, 2> broken{0xC141, 0x9A99};
  EXPECT_NEAR(decode_f32(broken, WordOrder::kABCD), -12.100244f, 1e-5f);
  EXPECT_NE(encode_f32(24.2f, WordOrder::kABCD), broken);
}

TEST(WordCodec, U32RoundTripsInEveryOrder) {
  for (WordOrder order : {WordOrder::kABCD, WordOrder::kCDAB, WordOrder::kBADC, WordOrder::kDCBA}) {
    for (std::uint32_t v : {0u, 1u, 0x12345678u, 0xFFFFFFFFu, 0x80000000u}) {
      const auto w = encode_u32(v, order);
      EXPECT_EQ(decode_u32(w, order), v);
    }
  }
  EXPECT_EQ(encode_u32(0x12345678u, WordOrder::kBADC),
            (std::array<std::uint16_t, 2>{0x3412, 0x7856}));
}

TEST(WordCodec, ScaledIntegerRegisters) {
  const ValueRegister pos_i32{110, RegisterType::kI32, 1e-4};
  std::uint16_t words[2];
  encode_value(pos_i32, WordOrder::kABCD, -123.4567, words);
  // -1234567 = 0xFFED2979
  EXPECT_EQ(words[0], 0xFFED);
  EXPECT_EQ(words[1], 0x2979);
  EXPECT_NEAR(decode_value(pos_i32, WordOrder::kABCD, words), -123.4567, 1e-9);

  const ValueRegister rate_i16{112, RegisterType::kI16, 0.01};
  encode_value(rate_i16, WordOrder::kABCD, -2.5, words);
  EXPECT_EQ(words[0], 0xFF06);  // -250
  EXPECT_NEAR(decode_value(rate_i16, WordOrder::kABCD, words), -2.5, 1e-12);

  const ValueRegister u16{4, RegisterType::kU16, 1.0};
  EXPECT_THROW(encode_value(u16, WordOrder::kABCD, 70000, words), hilt::Error);
  EXPECT_THROW(encode_value(u16, WordOrder::kABCD, -1, words), hilt::Error);
  const ValueRegister u32{4, RegisterType::kU32, 0.001};
  encode_value(u32, WordOrder::kCDAB, 359.999, words);
  EXPECT_EQ(decode_u32(std::array<std::uint16_t, 2>{words[0], words[1]}, WordOrder::kCDAB),
            359999u);
}

TEST(WordCodec, F32ValueRegisterRoundsToFloat) {
  const ValueRegister f{102, RegisterType::kF32, 1.0};
  std::uint16_t words[2];
  encode_value(f, WordOrder::kCDAB, 24.2, words);
  EXPECT_EQ(words[0], 0x999A);
  EXPECT_EQ(words[1], 0x41C1);
  EXPECT_FLOAT_EQ(static_cast<float>(decode_value(f, WordOrder::kCDAB, words)), 24.2f);
}

}  // namespace
}  // namespace hilt::turntable
