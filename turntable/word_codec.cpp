#include "turntable/word_codec.hpp"

#include <bit>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.hpp"

namespace hilt::turntable {
namespace {
std::uint16_t swap_bytes(std::uint16_t w) noexcept {
  return static_cast<std::uint16_t>((w << 8) | (w >> 8));
}
}  // namespace

std::array<std::uint16_t, 2> encode_u32(std::uint32_t value, WordOrder order) noexcept {
  const auto high = static_cast<std::uint16_t>(value >> 16);    // AB
  const auto low = static_cast<std::uint16_t>(value & 0xFFFF);  // CD
  switch (order) {
    case WordOrder::kABCD:
      return {high, low};
    case WordOrder::kCDAB:
      return {low, high};
    case WordOrder::kBADC:
      return {swap_bytes(high), swap_bytes(low)};
    case WordOrder::kDCBA:
      return {swap_bytes(low), swap_bytes(high)};
  }
  return {high, low};
}

std::uint32_t decode_u32(std::span<const std::uint16_t, 2> w, WordOrder order) noexcept {
  std::uint16_t high = w[0];
  std::uint16_t low = w[1];
  switch (order) {
    case WordOrder::kABCD:
      break;
    case WordOrder::kCDAB:
      high = w[1];
      low = w[0];
      break;
    case WordOrder::kBADC:
      high = swap_bytes(w[0]);
      low = swap_bytes(w[1]);
      break;
    case WordOrder::kDCBA:
      high = swap_bytes(w[1]);
      low = swap_bytes(w[0]);
      break;
  }
  return (static_cast<std::uint32_t>(high) << 16) | low;
}

std::array<std::uint16_t, 2> encode_f32(float value, WordOrder order) noexcept {
  return encode_u32(std::bit_cast<std::uint32_t>(value), order);
}

float decode_f32(std::span<const std::uint16_t, 2> words, WordOrder order) noexcept {
  return std::bit_cast<float>(decode_u32(words, order));
}

void encode_value(const ValueRegister& reg, WordOrder order, double value, std::uint16_t* out) {
  if (reg.type == RegisterType::kF32) {
    const auto w = encode_f32(static_cast<float>(value), order);
    out[0] = w[0];
    out[1] = w[1];
    return;
  }
  const double raw = std::round(value / reg.scale);
  auto check = [&](double lo, double hi) {
    if (!(raw >= lo && raw <= hi))
      throw Error("value " + std::to_string(value) + " does not fit a " + to_string(reg.type) +
                  " register with scale " + std::to_string(reg.scale) + " (register " +
                  std::to_string(reg.address) + ")");
  };
  switch (reg.type) {
    case RegisterType::kU16:
      check(0, 65535);
      out[0] = static_cast<std::uint16_t>(raw);
      return;
    case RegisterType::kI16:
      check(-32768, 32767);
      out[0] = static_cast<std::uint16_t>(static_cast<std::int16_t>(raw));
      return;
    case RegisterType::kU32: {
      check(0, 4294967295.0);
      const auto w = encode_u32(static_cast<std::uint32_t>(raw), order);
      out[0] = w[0];
      out[1] = w[1];
      return;
    }
    case RegisterType::kI32: {
      check(-2147483648.0, 2147483647.0);
      const auto w = encode_u32(static_cast<std::uint32_t>(static_cast<std::int32_t>(raw)), order);
      out[0] = w[0];
      out[1] = w[1];
      return;
    }
    case RegisterType::kF32:
      break;
  }
}

double decode_value(const ValueRegister& reg, WordOrder order,
                    const std::uint16_t* words) noexcept {
  const std::span<const std::uint16_t, 2> pair(words, 2);
  switch (reg.type) {
    case RegisterType::kU16:
      return words[0] * reg.scale;
    case RegisterType::kI16:
      return static_cast<std::int16_t>(words[0]) * reg.scale;
    case RegisterType::kU32:
      return decode_u32(pair, order) * reg.scale;
    case RegisterType::kI32:
      return static_cast<std::int32_t>(decode_u32(pair, order)) * reg.scale;
    case RegisterType::kF32:
      return decode_f32(pair, order);
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace hilt::turntable
