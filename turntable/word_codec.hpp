#pragma once
// Our own 32-bit <-> two-register codec for all four word orders. Debian 12's libmodbus 3.1.6 float
// setters are broken (modbus_set_float_abcd(24.2) writes C141 9A99), so libmodbus' float helpers
// are not used anywhere. Pinned by test vectors: 24.2f in ABCD is 41C1 999A.
#include <array>
#include <cstdint>
#include <span>

#include "turntable/register_map.hpp"

namespace hilt::turntable {

std::array<std::uint16_t, 2> encode_u32(std::uint32_t value, WordOrder order) noexcept;
std::uint32_t decode_u32(std::span<const std::uint16_t, 2> words, WordOrder order) noexcept;
std::array<std::uint16_t, 2> encode_f32(float value, WordOrder order) noexcept;
float decode_f32(std::span<const std::uint16_t, 2> words, WordOrder order) noexcept;

// An engineering value <-> the registers of `reg` (1 or 2 words written to out[0..]).
// encode throws hilt::Error when the scaled value does not fit the register type.
void encode_value(const ValueRegister& reg, WordOrder order, double value, std::uint16_t* out);
double decode_value(const ValueRegister& reg, WordOrder order, const std::uint16_t* words) noexcept;

}  // namespace hilt::turntable
