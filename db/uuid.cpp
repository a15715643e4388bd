#include "db/uuid.hpp"

#include <sys/random.h>

#include <array>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstring>

#include "core/error.hpp"

namespace hilt::db {
namespace {

void random_bytes(std::uint8_t* out, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::getrandom(out, size, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw Error(std::string("getrandom failed: ") + std::strerror(errno));
    }
    out += n;
    size -= static_cast<std::size_t>(n);
  }
}

}  // namespace

std::string uuid_v7_at(std::int64_t unix_ms) {
  std::array<std::uint8_t, 16> bytes{};
  random_bytes(bytes.data() + 6, 10);
  const auto ms = static_cast<std::uint64_t>(unix_ms);
  for (int i = 0; i < 6; ++i) bytes[static_cast<std::size_t>(i)] = (ms >> (40 - 8 * i)) & 0xff;
  bytes[6] = static_cast<std::uint8_t>(0x70 | (bytes[6] & 0x0f));  // version 7
  bytes[8] = static_cast<std::uint8_t>(0x80 | (bytes[8] & 0x3f));  // variant 10
  static constexpr char kHex[] = "0123456789abcdef";
  std::string text;
  text.reserve(36);
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    if (i == 4 || i == 6 || i == 8 || i == 10) text += '-';
    text += kHex[bytes[i] >> 4];
    text += kHex[bytes[i] & 0x0f];
  }
  return text;
}

std::string uuid_v7() {
  using namespace std::chrono;
  return uuid_v7_at(duration_cast<milliseconds>(system_clock::now().time_since_epoch()).count());
}

bool is_uuid(std::string_view text) noexcept {
  if (text.size() != 36) return false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const bool dash = i == 8 || i == 13 || i == 18 || i == 23;
    if (dash ? text[i] != '-' : std::isxdigit(static_cast<unsigned char>(text[i])) == 0)
      return false;
  }
  return true;
}

}  // namespace hilt::db
