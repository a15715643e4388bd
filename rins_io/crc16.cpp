// CRC-16/CCITT-FALSE of codec.hpp: slicing-by-8 tables, and carry-less multiplication (PCLMULQDQ)
// for messages of 16 bytes or more where the CPU has it. A capture is checked frame by frame (86
// bytes each): the tables cost about 3.6 instructions a byte, the folding about one. Other CPUs
// (and other architectures, where the x86 part is not compiled) take the tables.
#if defined(__x86_64__) || defined(__i386__)
#define HILT_CRC16_CLMUL 1
#include <immintrin.h>
#else
#define HILT_CRC16_CLMUL 0
#endif

#include <array>
#include <boost/crc.hpp>

#include "rins_io/codec.hpp"

namespace hilt::rins_io {
namespace {

constexpr unsigned kPoly = 0x1021;

// kCrcTable[k][b]: the CRC register contribution of byte b followed by k zero bytes (MSB first).
using CrcTables = std::array<std::array<std::uint16_t, 256>, 8>;
constexpr CrcTables make_crc_tables() {
  CrcTables t{};
  for (unsigned b = 0; b < 256; ++b) {
    unsigned crc = b << 8;
    for (int bit = 0; bit < 8; ++bit) crc = (crc & 0x8000) ? (crc << 1) ^ kPoly : crc << 1;
    t[0][b] = static_cast<std::uint16_t>(crc);
  }
  for (std::size_t k = 1; k < 8; ++k) {
    for (unsigned b = 0; b < 256; ++b) {
      const unsigned prev = t[k - 1][b];
      t[k][b] = static_cast<std::uint16_t>((prev << 8) ^ t[0][prev >> 8]);
    }
  }
  return t;
}
constexpr CrcTables kCrcTable = make_crc_tables();

// The register `crc` advanced over n bytes.
unsigned crc_by_tables(unsigned crc, const std::uint8_t* p, std::size_t n) noexcept {
  // Eight bytes per step: the 16-bit register is folded into the first two, the other six enter
  // through their own table, so the eight lookups are independent of each other.
  for (; n >= 8; n -= 8, p += 8) {
    crc = kCrcTable[7][(crc >> 8) ^ p[0]] ^ kCrcTable[6][(crc & 0xFF) ^ p[1]] ^ kCrcTable[5][p[2]] ^
          kCrcTable[4][p[3]] ^ kCrcTable[3][p[4]] ^ kCrcTable[2][p[5]] ^ kCrcTable[1][p[6]] ^
          kCrcTable[0][p[7]];
  }
  for (; n > 0; --n, ++p) crc = ((crc << 8) & 0xFFFF) ^ kCrcTable[0][(crc >> 8) ^ *p];
  return crc;
}

#if HILT_CRC16_CLMUL
// x^n mod P(x), P = x^16 + 0x1021.
constexpr std::uint64_t x_pow_mod(int n) {
  unsigned r = 1;
  for (int i = 0; i < n; ++i) r = (r & 0x8000) ? ((r << 1) ^ kPoly) & 0xFFFF : r << 1;
  return r;
}

// kInitTerm[n]: what the init 0xFFFF adds to the CRC of n bytes (the register's 0xFFFF run through
// n zero bytes): the CRC is linear, so CRC(M) = CRC_from_0(M) ^ kInitTerm[n].
constexpr std::size_t kMaxClmulBytes = 1024;
constexpr std::array<std::uint16_t, kMaxClmulBytes + 1> make_init_terms() {
  std::array<std::uint16_t, kMaxClmulBytes + 1> t{};
  unsigned crc = 0xFFFF;
  for (std::size_t n = 0; n <= kMaxClmulBytes; ++n) {
    t[n] = static_cast<std::uint16_t>(crc);
    crc = ((crc << 8) & 0xFFFF) ^ kCrcTable[0][crc >> 8];
  }
  return t;
}
constexpr auto kInitTerm = make_init_terms();

// pshufb masks: from kReverse + 16 - r, the first r bytes of a load reversed into the lowest r
// bytes of the register, the rest zero (0x80).
alignas(16) constexpr std::array<std::uint8_t, 32> kReverse{
    15,   14,   13,   12,   11,   10,   9,    8,    7,    6,    5,    4,    3,    2,    1,    0,
    0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80};

// The first `r` (1..16) bytes at p as a polynomial, the first byte highest.
__attribute__((target("pclmul,ssse3"))) __m128i load_block(const std::uint8_t* p,
                                                           std::size_t r) noexcept {
  const __m128i mask = _mm_loadu_si128(reinterpret_cast<const __m128i*>(kReverse.data() + 16 - r));
  return _mm_shuffle_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)), mask);
}

// The message as a polynomial over GF(2), first byte highest, folded 16 bytes at a time: with A
// the polynomial so far and B the next 16 bytes, A x^128 + B = hi(A) x^192 + lo(A) x^128 + B, where
// x^192 and x^128 are taken mod P so that the products stay within 80 bits. The first block holds
// the n % 16 bytes that do not fill one. At the end two folds by x^64 leave 64 bits, whose CRC
// from 0 (eight table lookups) is the message's; the init 0xFFFF adds kInitTerm[n].
__attribute__((target("pclmul,ssse3"))) unsigned crc_by_clmul(const std::uint8_t* p,
                                                              std::size_t n) noexcept {
  const __m128i k128_192 = _mm_set_epi64x(static_cast<long long>(x_pow_mod(192)),
                                          static_cast<long long>(x_pow_mod(128)));
  const std::size_t first = n % 16 == 0 ? 16 : n % 16;
  __m128i a = load_block(p, first);
  for (std::size_t at = first; at < n; at += 16) {
    a = _mm_xor_si128(_mm_xor_si128(_mm_clmulepi64_si128(a, k128_192, 0x11),
                                    _mm_clmulepi64_si128(a, k128_192, 0x00)),
                      load_block(p + at, 16));
  }
  const __m128i k64 = _mm_set_epi64x(0, static_cast<long long>(x_pow_mod(64)));
  for (int fold = 0; fold < 2; ++fold) {
    a = _mm_xor_si128(_mm_clmulepi64_si128(a, k64, 0x01), _mm_move_epi64(a));
  }
  const auto u = static_cast<std::uint64_t>(_mm_cvtsi128_si64(a));
  unsigned crc = kInitTerm[n];
  for (int i = 0; i < 8; ++i) crc ^= kCrcTable[7 - i][(u >> (56 - 8 * i)) & 0xFF];
  return crc;
}

bool cpu_has_clmul() noexcept {
  return __builtin_cpu_supports("pclmul") && __builtin_cpu_supports("ssse3");
}
#endif  // HILT_CRC16_CLMUL

}  // namespace

std::uint16_t crc16_ccitt_false(std::span<const std::uint8_t> bytes) noexcept {
#if HILT_CRC16_CLMUL
  static const bool clmul = cpu_has_clmul();
  if (clmul && bytes.size() >= 16 && bytes.size() <= kMaxClmulBytes) {
    return static_cast<std::uint16_t>(crc_by_clmul(bytes.data(), bytes.size()));
  }
#endif
  return static_cast<std::uint16_t>(crc_by_tables(0xFFFF, bytes.data(), bytes.size()));
}

std::uint16_t crc16_ccitt_false_boost(std::span<const std::uint8_t> bytes) noexcept {
  boost::crc_optimal<16, 0x1021, 0xFFFF, 0, false, false> crc;
  crc.process_bytes(bytes.data(), bytes.size());
  return static_cast<std::uint16_t>(crc.checksum());
}

}  // namespace hilt::rins_io
