#pragma once
// Frame codec of ICD RINS-SER-1: CRC-16/CCITT-FALSE, encoding of every message into a complete
// frame, decoding of a frame's payload into a message.
#include <cstdint>
#include <span>
#include <vector>

#include "rins_io/messages.hpp"

namespace hilt::rins_io {

// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, xorout 0), in rins_io/crc16.cpp:
// carry-less multiplication (PCLMULQDQ) where the CPU has it, else slicing-by-8 tables. The
// benchmark (bench/rins_io_bench.cpp, BM_Crc*): 13 ns a NAV frame against the tables' 32.
std::uint16_t crc16_ccitt_false(std::span<const std::uint8_t> bytes) noexcept;
// The same CRC through Boost.CRC (boost::crc_optimal<16, 0x1021, 0xFFFF, 0, false, false>): the
// reference the tests compare against, and the baseline of the benchmark.
std::uint16_t crc16_ccitt_false_boost(std::span<const std::uint8_t> bytes) noexcept;

// Appends one complete frame (sync, id, length, payload, CRC) to out.
void append_frame(std::uint8_t id, std::span<const std::uint8_t> payload,
                  std::vector<std::uint8_t>& out);

void encode(const NavFrame& m, std::vector<std::uint8_t>& out);
void encode(const ImuFrame& m, std::vector<std::uint8_t>& out);
void encode(const Ack& m, std::vector<std::uint8_t>& out);
void encode(const SetScheme& m, std::vector<std::uint8_t>& out);
void encode(const StartScheme& m, std::vector<std::uint8_t>& out);
void encode(const Stop& m, std::vector<std::uint8_t>& out);
void encode(const SetCompensation& m, std::vector<std::uint8_t>& out);
void encode(const NavReset& m, std::vector<std::uint8_t>& out);
void encode(const Message& m, std::vector<std::uint8_t>& out);
void encode(const Command& m, std::vector<std::uint8_t>& out);

// Convenience: one frame as a fresh vector.
template <class M>
std::vector<std::uint8_t> encode_frame(const M& m) {
  std::vector<std::uint8_t> out;
  encode(m, out);
  return out;
}

std::uint8_t message_id(const Message& m) noexcept;
std::uint8_t message_id(const Command& m) noexcept;

enum class DecodeStatus { kOk, kUnknownId, kBadLength };

// Decodes the payload of a frame whose CRC has been checked. Never throws.
DecodeStatus decode(std::uint8_t id, std::span<const std::uint8_t> payload, Message& out) noexcept;
// Payload sizes of the ICD; -1 for an id the ICD does not define.
int payload_size(std::uint8_t id) noexcept;

// Fast path for the parser's hot loop: NAV payload (84 bytes) to a NavFrame.
NavFrame decode_nav(std::span<const std::uint8_t, kNavPayloadBytes> payload) noexcept;

}  // namespace hilt::rins_io
