#pragma once
// Little-endian field access for ICD payloads (all multi-byte fields are little-endian, IEEE-754).
#include <bit>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace hilt::rins_io {

template <class T>
inline void put_le(std::uint8_t* p, T value) noexcept {
  static_assert(std::is_trivially_copyable_v<T>);
  using U = std::conditional_t<
      sizeof(T) == 8, std::uint64_t,
      std::conditional_t<sizeof(T) == 4, std::uint32_t,
                         std::conditional_t<sizeof(T) == 2, std::uint16_t, std::uint8_t>>>;
  const U bits = std::bit_cast<U>(value);
  if constexpr (std::endian::native == std::endian::little) {
    std::memcpy(p, &bits, sizeof(U));  // one store, where the loop was one per byte
  } else {
    for (std::size_t i = 0; i < sizeof(T); ++i) p[i] = static_cast<std::uint8_t>(bits >> (8 * i));
  }
}

template <class T>
inline T get_le(const std::uint8_t* p) noexcept {
  static_assert(std::is_trivially_copyable_v<T>);
  using U = std::conditional_t<
      sizeof(T) == 8, std::uint64_t,
      std::conditional_t<sizeof(T) == 4, std::uint32_t,
                         std::conditional_t<sizeof(T) == 2, std::uint16_t, std::uint8_t>>>;
  if constexpr (std::endian::native == std::endian::little) {
    U bits;
    std::memcpy(&bits, p, sizeof(U));
    return std::bit_cast<T>(bits);
  } else {
    U bits = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) bits |= static_cast<U>(U{p[i]} << (8 * i));
    return std::bit_cast<T>(bits);
  }
}

}  // namespace hilt::rins_io
